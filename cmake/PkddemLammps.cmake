# Which LAMMPS pkddemplugin.so is built against: defines the imported target LAMMPS::lammps
# (headers, compile definitions, MPI; the library where one is known) and
#   PKDDEM_LAMMPS_VERSION_STRING  "29 Sep 2021": the registered plugin version (version_pkddem.h)
#   PKDDEM_LAMMPS_VERSION_NUMBER  20210929: for engine/lammps_compat.h's choices between API generations
#   PKDDEM_LAMMPS_KIND            wheel | source | installed
#   PKDDEM_LAMMPS_API_DEFINES     PKDDEM_HAS_<API>=0/1: which generation of each engine call this
#                                 LAMMPS's headers have (engine/lammps_compat.h chooses by them)
# Three ways (docs/install.md):
#   -DLAMMPS_SOURCE_DIR=/path/to/lammps/src   a LAMMPS source tree (LAMMPS's plugin convention):
#       headers and version.h from there; the library from -DLAMMPS_LIBRARY=.../liblammps.so or
#       -DLAMMPS_BUILD_DIR=<its CMake build folder>, whose CMakeCache.txt also gives the integer
#       sizes, exceptions and MPI wrapper that LAMMPS was built with. With neither, the plugin
#       links to no liblammps: the lmp that loads it provides the symbols.
#   -DLAMMPS_DIR=<prefix>/lib/cmake/LAMMPS    an installed LAMMPS (its LAMMPSConfig.cmake); all
#       the headers the plugin includes must be installed (29 Sep 2021's install has no fmt/:
#       there, give LAMMPS_SOURCE_DIR and LAMMPS_LIBRARY=<prefix>/lib/liblammps.so instead)
#   neither: the pinned wheel in PKDDEM_VENV (the default; scripts/bootstrap.sh makes it)
# MPI: the system's find_package(MPI) (set MPI_CXX_COMPILER to choose the wrapper), except for
# the wheel, whose own MPICH wrapper is used.

# The oldest LAMMPS the plugin builds and passes the core integration tests against: Debian 12's
# lammps 20220106 (stable 29 Sep 2021, Update 2; scripts/test_site_lammps.sh).
set(PKDDEM_LAMMPS_MIN_VERSION 20210929)
set(PKDDEM_LAMMPS_MIN_VERSION_STRING "29 Sep 2021")

set(LAMMPS_SOURCE_DIR "" CACHE PATH
    "src/ of a LAMMPS source tree to build against (instead of the wheel)")
set(LAMMPS_BUILD_DIR "" CACHE PATH
    "CMake build folder of that LAMMPS (its liblammps.so, CMakeCache.txt)")
set(LAMMPS_LIBRARY "" CACHE FILEPATH "liblammps.so of that LAMMPS")
set(LAMMPS_SIZES "smallbig" CACHE STRING
    "LAMMPS integer sizes (smallbig, bigbig, smallsmall), unless read from LAMMPS_BUILD_DIR")
option(LAMMPS_EXCEPTIONS
       "LAMMPS was built with LAMMPS_EXCEPTIONS, unless read from LAMMPS_BUILD_DIR" OFF)

set(_pkddem_months Jan Feb Mar Apr May Jun Jul Aug Sep Oct Nov Dec)

# "29 Sep 2021" (version.h's LAMMPS_VERSION) -> 20210929
function(pkddem_version_number_from_string text out)
  if(NOT text MATCHES "^([0-9]+) ([A-Z][a-z][a-z]) ([0-9][0-9][0-9][0-9])$")
    message(FATAL_ERROR "pkddem: cannot read a LAMMPS version from \"${text}\"")
  endif()
  set(year ${CMAKE_MATCH_3})
  list(FIND _pkddem_months "${CMAKE_MATCH_2}" month)
  math(EXPR number "${year} * 10000 + (${month} + 1) * 100 + ${CMAKE_MATCH_1}")
  set(${out} ${number} PARENT_SCOPE)
endfunction()

# 20210929 -> "29 Sep 2021", as LAMMPS writes it
function(pkddem_version_string_from_number number out)
  math(EXPR year "${number} / 10000")
  math(EXPR month "(${number} / 100) % 100 - 1")
  math(EXPR day "${number} % 100")
  list(GET _pkddem_months ${month} month_name)
  set(${out} "${day} ${month_name} ${year}" PARENT_SCOPE)
endfunction()

# A LAMMPSConfigVersion.cmake's version -> 20210929: "20210929" (LAMMPS before 2023) or
# "2025.7.22.4" (year.month.day.update, later ones)
function(pkddem_version_number_from_package text out)
  if(text MATCHES "^([0-9][0-9][0-9][0-9])([0-9][0-9])([0-9][0-9])$")
    set(${out} ${text} PARENT_SCOPE)
  elseif(text MATCHES "^([0-9][0-9][0-9][0-9])\\.([0-9]+)\\.([0-9]+)")
    math(EXPR number "${CMAKE_MATCH_1} * 10000 + ${CMAKE_MATCH_2} * 100 + ${CMAKE_MATCH_3}")
    set(${out} ${number} PARENT_SCOPE)
  else()
    message(FATAL_ERROR "pkddem: cannot read a LAMMPS version from the package version \"${text}\"")
  endif()
endfunction()

# version.h's LAMMPS_VERSION -> 20210929, or "" if there is no version.h
function(pkddem_version_number_from_header dir out)
  set(${out} "" PARENT_SCOPE)
  if(EXISTS "${dir}/version.h")
    file(STRINGS "${dir}/version.h" line REGEX "#define LAMMPS_VERSION ")
    if(NOT line MATCHES "#define LAMMPS_VERSION \"([^\"]*)\"")
      message(FATAL_ERROR "pkddem: no LAMMPS_VERSION in ${dir}/version.h")
    endif()
    pkddem_version_number_from_string("${CMAKE_MATCH_1}" number)
    set(${out} ${number} PARENT_SCOPE)
  endif()
endfunction()

# a value of another project's CMakeCache.txt, or "" (a build folder's LAMMPS settings)
function(pkddem_read_cache cache name out)
  file(STRINGS "${cache}" line REGEX "^${name}:[A-Z]+=")
  string(REGEX REPLACE "^${name}:[A-Z]+=" "" value "${line}")
  set(${out} "${value}" PARENT_SCOPE)
endfunction()

# Every header the plugin's sources include from LAMMPS: checked where they come from, so a
# LAMMPS that lacks one fails here with its name, not in the middle of the build.
set(_pkddem_lammps_headers atom.h comm.h domain.h error.h fix.h force.h lammps.h memory.h
    modify.h neigh_list.h neighbor.h output.h pair.h update.h utils.h fmt/format.h)
function(pkddem_check_headers dirs where)
  foreach(header ${_pkddem_lammps_headers})
    set(found FALSE)
    foreach(dir ${dirs})
      if(EXISTS "${dir}/${header}")
        set(found TRUE)
      endif()
    endforeach()
    if(NOT found)
      message(FATAL_ERROR "pkddem: ${where} lacks the LAMMPS header ${header} (looked in ${dirs}). "
        "An installed LAMMPS may ship only some of its headers (29 Sep 2021 installs no fmt/): "
        "build against its source tree instead, -DLAMMPS_SOURCE_DIR=/path/to/lammps/src "
        "-DLAMMPS_LIBRARY=<prefix>/lib/liblammps.so")
    endif()
  endforeach()
endfunction()

set(_pkddem_mpi_from_wheel FALSE)
if(LAMMPS_SOURCE_DIR)
  # --- a LAMMPS source tree ---
  set(PKDDEM_LAMMPS_KIND source)
  get_filename_component(LAMMPS_SOURCE_DIR "${LAMMPS_SOURCE_DIR}" ABSOLUTE)
  if(NOT EXISTS "${LAMMPS_SOURCE_DIR}/lammps.h" AND EXISTS "${LAMMPS_SOURCE_DIR}/src/lammps.h")
    message(FATAL_ERROR "pkddem: LAMMPS_SOURCE_DIR must be the tree's src/ folder: "
      "${LAMMPS_SOURCE_DIR}/src")
  endif()
  pkddem_check_headers("${LAMMPS_SOURCE_DIR}" "LAMMPS_SOURCE_DIR ${LAMMPS_SOURCE_DIR}")
  pkddem_version_number_from_header("${LAMMPS_SOURCE_DIR}" PKDDEM_LAMMPS_VERSION_NUMBER)
  if(NOT PKDDEM_LAMMPS_VERSION_NUMBER)
    message(FATAL_ERROR "pkddem: no version.h in LAMMPS_SOURCE_DIR ${LAMMPS_SOURCE_DIR}")
  endif()
  set(_defines "")
  if(LAMMPS_BUILD_DIR)
    get_filename_component(LAMMPS_BUILD_DIR "${LAMMPS_BUILD_DIR}" ABSOLUTE)
    if(NOT EXISTS "${LAMMPS_BUILD_DIR}/CMakeCache.txt")
      message(FATAL_ERROR
        "pkddem: LAMMPS_BUILD_DIR ${LAMMPS_BUILD_DIR} is not a CMake build folder")
    endif()
    pkddem_read_cache("${LAMMPS_BUILD_DIR}/CMakeCache.txt" LAMMPS_SIZES _sizes)
    pkddem_read_cache("${LAMMPS_BUILD_DIR}/CMakeCache.txt" LAMMPS_EXCEPTIONS _exceptions)
    pkddem_read_cache("${LAMMPS_BUILD_DIR}/CMakeCache.txt" BUILD_MPI _build_mpi)
    pkddem_read_cache("${LAMMPS_BUILD_DIR}/CMakeCache.txt" MPI_CXX_COMPILER _mpicxx)
    if(_sizes)
      set(LAMMPS_SIZES "${_sizes}")
    endif()
    if(_exceptions)
      set(LAMMPS_EXCEPTIONS "${_exceptions}")
    endif()
    if(NOT _build_mpi)
      message(FATAL_ERROR "pkddem: the LAMMPS in ${LAMMPS_BUILD_DIR} was built without MPI "
        "(BUILD_MPI off): pkddem needs an MPI build of LAMMPS")
    endif()
    # the same MPI as that LAMMPS, unless one was named here
    if(_mpicxx AND NOT MPI_CXX_COMPILER)
      set(MPI_CXX_COMPILER "${_mpicxx}" CACHE FILEPATH "MPI wrapper of the LAMMPS build")
    endif()
    if(NOT LAMMPS_LIBRARY)
      file(GLOB _libs "${LAMMPS_BUILD_DIR}/liblammps*.so")
      if(NOT _libs)
        message(FATAL_ERROR "pkddem: no liblammps.so in LAMMPS_BUILD_DIR ${LAMMPS_BUILD_DIR}: "
          "build LAMMPS with -D BUILD_SHARED_LIBS=on (plugins need it)")
      endif()
      list(GET _libs 0 _lib)
      set(LAMMPS_LIBRARY "${_lib}" CACHE FILEPATH "liblammps.so of that LAMMPS" FORCE)
    endif()
  endif()
  string(TOUPPER "${LAMMPS_SIZES}" _sizes)
  list(APPEND _defines "LAMMPS_${_sizes}")
  if(LAMMPS_EXCEPTIONS)
    list(APPEND _defines LAMMPS_EXCEPTIONS)
  endif()
  find_package(MPI REQUIRED COMPONENTS CXX)
  if(LAMMPS_LIBRARY)
    add_library(LAMMPS::lammps SHARED IMPORTED)
    set_target_properties(LAMMPS::lammps PROPERTIES IMPORTED_LOCATION "${LAMMPS_LIBRARY}")
  else()
    add_library(LAMMPS::lammps INTERFACE IMPORTED)
  endif()
  set_target_properties(LAMMPS::lammps PROPERTIES
    INTERFACE_INCLUDE_DIRECTORIES "${LAMMPS_SOURCE_DIR}"
    INTERFACE_COMPILE_DEFINITIONS "${_defines}"
    INTERFACE_LINK_LIBRARIES MPI::MPI_CXX)
  set(_where "LAMMPS_SOURCE_DIR ${LAMMPS_SOURCE_DIR}")
elseif(LAMMPS_DIR)
  # --- an installed LAMMPS, through its CMake package ---
  set(PKDDEM_LAMMPS_KIND installed)
  find_package(LAMMPS CONFIG REQUIRED)
  get_target_property(_includes LAMMPS::lammps INTERFACE_INCLUDE_DIRECTORIES)
  pkddem_check_headers("${_includes}" "the installed LAMMPS of LAMMPS_DIR ${LAMMPS_DIR}")
  set(PKDDEM_LAMMPS_VERSION_NUMBER "")
  foreach(dir ${_includes})
    if(NOT PKDDEM_LAMMPS_VERSION_NUMBER)
      pkddem_version_number_from_header("${dir}" PKDDEM_LAMMPS_VERSION_NUMBER)
    endif()
  endforeach()
  if(NOT PKDDEM_LAMMPS_VERSION_NUMBER)
    pkddem_version_number_from_package("${LAMMPS_VERSION}" PKDDEM_LAMMPS_VERSION_NUMBER)
  endif()
  set(_where "LAMMPS_DIR ${LAMMPS_DIR}")
else()
  # --- the pinned wheel in .venv (the default) ---
  set(PKDDEM_LAMMPS_KIND wheel)
  file(GLOB _lammps_pkg "${PKDDEM_VENV}/lib/python3*/site-packages/lammps")
  if(NOT _lammps_pkg)
    message(FATAL_ERROR "No lammps wheel in ${PKDDEM_VENV}: run scripts/bootstrap.sh, or build "
      "against another LAMMPS with -DLAMMPS_SOURCE_DIR=/path/to/lammps/src (docs/install.md)")
  endif()
  set(LAMMPS_PACKAGE_DIR "${_lammps_pkg}" CACHE PATH "the lammps wheel's package folder")
  set(MPI_CXX_COMPILER "${PKDDEM_VENV}/bin/mpicxx" CACHE FILEPATH "MPICH wheel's wrapper")
  find_package(MPI REQUIRED COMPONENTS CXX)
  # The wheel's own LAMMPSConfig.cmake points at files the wheel does not ship, so the imported
  # target is declared here from what the wheel does ship: headers and liblammps.so.0; its
  # version from the package's version file (the wheel has no version.h).
  add_library(LAMMPS::lammps SHARED IMPORTED)
  set_target_properties(LAMMPS::lammps PROPERTIES
    IMPORTED_LOCATION "${LAMMPS_PACKAGE_DIR}/liblammps.so.0"
    INTERFACE_INCLUDE_DIRECTORIES "${LAMMPS_PACKAGE_DIR}/include/lammps"
    INTERFACE_COMPILE_DEFINITIONS "LAMMPS_SMALLBIG"
    INTERFACE_LINK_LIBRARIES MPI::MPI_CXX)
  file(STRINGS "${LAMMPS_PACKAGE_DIR}/cmake/LAMMPS/LAMMPSConfigVersion.cmake" _line
       REGEX "set\\(PACKAGE_VERSION \"")
  if(NOT _line MATCHES "PACKAGE_VERSION \"([^\"]*)\"")
    message(FATAL_ERROR "pkddem: no version in the wheel's LAMMPSConfigVersion.cmake")
  endif()
  pkddem_version_number_from_package("${CMAKE_MATCH_1}" PKDDEM_LAMMPS_VERSION_NUMBER)
  set(_where "${LAMMPS_PACKAGE_DIR}")
endif()

pkddem_version_string_from_number(${PKDDEM_LAMMPS_VERSION_NUMBER} PKDDEM_LAMMPS_VERSION_STRING)
if(PKDDEM_LAMMPS_VERSION_NUMBER LESS PKDDEM_LAMMPS_MIN_VERSION)
  message(FATAL_ERROR "pkddem: ${_where} is LAMMPS ${PKDDEM_LAMMPS_VERSION_STRING}; pkddem needs "
    "LAMMPS ${PKDDEM_LAMMPS_MIN_VERSION_STRING} or newer")
endif()
message(STATUS "pkddem: building against LAMMPS ${PKDDEM_LAMMPS_VERSION_STRING} "
  "(${PKDDEM_LAMMPS_KIND}: ${_where}), MPI ${MPI_CXX_COMPILER}")

# Which generation of each API engine/lammps_compat.h calls these headers have: LAMMPS after 2021 replaced
# several calls (neighbor->request + requests[i]->flags by add_request, forward_comm_fix by
# forward_comm overloads, ...) over more than one release, so each is tested on the headers
# themselves rather than guessed from the version. Cached; tested again for another LAMMPS.
include(CheckCXXSourceCompiles)
get_target_property(_api_includes LAMMPS::lammps INTERFACE_INCLUDE_DIRECTORIES)
get_target_property(_api_defines LAMMPS::lammps INTERFACE_COMPILE_DEFINITIONS)
set(_api_signature "${_api_includes};${_api_defines};${PKDDEM_LAMMPS_VERSION_NUMBER}")
set(_api_names ADD_REQUEST GET_FIX_BY_ID GET_FIX_LIST GET_COMPUTE_BY_STYLE COMM_BRICK
    FORWARD_COMM_OVERLOADS REVERSE_COMM_VARIABLE PERATOM_VECTOR UTILS_STRING_NUMERIC
    UTILS_LOGICAL)
if(NOT "${PKDDEM_API_CHECKED_FOR}" STREQUAL "${_api_signature}")
  foreach(name ${_api_names})
    unset(PKDDEM_HAS_${name} CACHE)
  endforeach()
endif()
set(PKDDEM_API_CHECKED_FOR "${_api_signature}" CACHE INTERNAL "LAMMPS the API checks are for")

set(CMAKE_REQUIRED_INCLUDES ${_api_includes} ${MPI_CXX_INCLUDE_DIRS})
set(CMAKE_REQUIRED_DEFINITIONS "")
foreach(def ${_api_defines})
  list(APPEND CMAKE_REQUIRED_DEFINITIONS "-D${def}")
endforeach()
set(CMAKE_REQUIRED_FLAGS "-std=c++17")
set(CMAKE_REQUIRED_QUIET ON)
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)
set(_api_head "")
foreach(header atom.h comm.h modify.h neighbor.h utils.h)
  string(APPEND _api_head "#include \"${header}\"\n")
endforeach()
string(APPEND _api_head "#include <string>\n#include <vector>\nusing namespace LAMMPS_NS;\n")
function(pkddem_check_api name body)
  check_cxx_source_compiles("${_api_head}${body}" PKDDEM_HAS_${name})
endfunction()
pkddem_check_api(ADD_REQUEST "void f(Neighbor *n, Pair *p) {
  n->add_request(p, NeighConst::REQ_SIZE | NeighConst::REQ_NEWTON_OFF); }")
pkddem_check_api(GET_FIX_BY_ID
  "Fix *f(Modify *m) { return m->get_fix_by_id(std::string(\"x\")); }")
pkddem_check_api(GET_FIX_LIST
  "const std::vector<Fix *> &f(Modify *m) { return m->get_fix_list(); }")
pkddem_check_api(GET_COMPUTE_BY_STYLE
  "bool f(Modify *m) { return m->get_compute_by_style(\"x\").empty(); }")
pkddem_check_api(COMM_BRICK "int f(Comm *c) { return c->style == Comm::BRICK; }")
pkddem_check_api(FORWARD_COMM_OVERLOADS
  "void f(Comm *c, Fix *x, Pair *p) { c->forward_comm(x, 3); c->forward_comm(p); }")
pkddem_check_api(REVERSE_COMM_VARIABLE "void f(Comm *c, Fix *x) { c->reverse_comm_variable(x); }")
pkddem_check_api(PERATOM_VECTOR "std::size_t f(Atom *a) { return a->peratom.size(); }")
pkddem_check_api(UTILS_STRING_NUMERIC
  "double f(LAMMPS *l) { return utils::numeric(\"f\", 1, std::string(\"1\"), false, l); }")
pkddem_check_api(UTILS_LOGICAL
  "int f(LAMMPS *l) { return utils::logical(\"f\", 1, std::string(\"yes\"), false, l); }")
unset(CMAKE_TRY_COMPILE_TARGET_TYPE)
unset(CMAKE_REQUIRED_INCLUDES)
unset(CMAKE_REQUIRED_DEFINITIONS)
unset(CMAKE_REQUIRED_FLAGS)
set(PKDDEM_LAMMPS_API_DEFINES "")
set(_api_old "")
foreach(name ${_api_names})
  if(PKDDEM_HAS_${name})
    list(APPEND PKDDEM_LAMMPS_API_DEFINES PKDDEM_HAS_${name}=1)
  else()
    list(APPEND PKDDEM_LAMMPS_API_DEFINES PKDDEM_HAS_${name}=0)
    list(APPEND _api_old ${name})
  endif()
endforeach()
if(_api_old)
  string(REPLACE ";" ", " _api_old "${_api_old}")
  message(STATUS "pkddem: this LAMMPS has the older form of: ${_api_old} (engine/lammps_compat.h)")
endif()
