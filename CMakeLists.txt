cmake_minimum_required(VERSION 3.20)
project(pkddem VERSION 0.1.0 LANGUAGES CXX)

# pkddem: the USER-PKDDEM LAMMPS plugin (pkddemplugin.so) and its tests.
# Built against the pinned LAMMPS and MPICH wheels in .venv (scripts/bootstrap.sh makes it), or
# a LAMMPS of the site's own (cmake/PkddemLammps.cmake, docs/install.md).

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

set(PKDDEM_VENV "${CMAKE_SOURCE_DIR}/.venv" CACHE PATH "virtual environment with the wheels")
find_package(Python3 REQUIRED COMPONENTS Interpreter)
# The LAMMPS to build against (the wheel unless -DLAMMPS_SOURCE_DIR or -DLAMMPS_DIR says
# otherwise), its MPI and version: LAMMPS::lammps, PKDDEM_LAMMPS_VERSION_STRING and _NUMBER.
include(cmake/PkddemLammps.cmake)

# No semantic interposition: calls within the plugin (to its own non-inline functions) are
# direct and may be inlined, not made through the PLT as -fPIC otherwise requires.
add_compile_options(-Wall -Wextra -fno-semantic-interposition)

# Engine-free physics kernels: no LAMMPS types, unit-tested alone.
include(cmake/PkddemCore.cmake)
pkddem_add_core(pkddem_core "${CMAKE_SOURCE_DIR}/src")

# The LAMMPS plugin: LAMMPS loads every file on LAMMPS_PLUGIN_PATH ending in plugin.so.
configure_file(src/USER-PKDDEM/version_pkddem.h.in version_pkddem.h @ONLY)
add_library(pkddemplugin MODULE
  src/USER-PKDDEM/pkddem_plugin.cpp
  src/USER-PKDDEM/pair_ssdem.cpp
  src/USER-PKDDEM/fix_ssdem_state.cpp
  src/USER-PKDDEM/fix_wall_pkd.cpp
  src/USER-PKDDEM/fix_hsdem.cpp
  src/USER-PKDDEM/fix_gravity_tree.cpp
  src/USER-PKDDEM/compute_wall_pkd_atom.cpp)
set_target_properties(pkddemplugin PROPERTIES PREFIX "" SUFFIX ".so")
target_include_directories(pkddemplugin PRIVATE "${CMAKE_CURRENT_BINARY_DIR}")
target_link_libraries(pkddemplugin PRIVATE pkddem_core LAMMPS::lammps)
# engine/lammps_compat.h chooses between LAMMPS API generations by these (cmake/PkddemLammps.cmake)
target_compile_definitions(pkddemplugin PRIVATE
  PKDDEM_LAMMPS_VERSION_NUMBER=${PKDDEM_LAMMPS_VERSION_NUMBER} ${PKDDEM_LAMMPS_API_DEFINES})

# pkddem-liggghts (src/LIGGGHTS/, docs/liggghts.md): LIGGGHTS 3.8 with pkddem's styles, where
# Debian's liggghts, libliggghts-dev and libopenmpi-dev are installed. A project of its own, built
# into build/liggghts/ by Debian's Open MPI mpicxx: never mixed with the MPICH wheel above.
find_library(PKDDEM_LIGGGHTS_LIBRARY liggghts)
if(EXISTS /usr/include/liggghts/lammps.h AND PKDDEM_LIGGGHTS_LIBRARY AND EXISTS /usr/bin/mpicxx)
  include(ExternalProject)
  ExternalProject_Add(pkddem-liggghts
    SOURCE_DIR "${CMAKE_SOURCE_DIR}/src/LIGGGHTS"
    BINARY_DIR "${CMAKE_BINARY_DIR}/liggghts"
    CMAKE_ARGS -DCMAKE_CXX_COMPILER=/usr/bin/mpicxx -DCMAKE_BUILD_TYPE=${CMAKE_BUILD_TYPE}
    INSTALL_COMMAND ""
    BUILD_ALWAYS 1)
else()
  message(STATUS "pkddem: no LIGGGHTS 3.8 (liggghts, libliggghts-dev): pkddem-liggghts not built")
endif()

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()

# Benchmarks (bench/): built, never run as tests.
add_executable(pkddem_kernel_cost bench/kernel_cost.cpp)
target_link_libraries(pkddem_kernel_cost PRIVATE pkddem_core)
set_target_properties(pkddem_kernel_cost PROPERTIES RUNTIME_OUTPUT_DIRECTORY bench)
add_executable(pkddem_gravity_cost bench/gravity_cost.cpp)
target_link_libraries(pkddem_gravity_cost PRIVATE pkddem_core)
set_target_properties(pkddem_gravity_cost PROPERTIES RUNTIME_OUTPUT_DIRECTORY bench)
# bench/gravity/run_gravity_bench.py: the tree on particles read from a file.
add_executable(pkddem_gravity_bench bench/gravity/gravity_bench.cpp)
target_link_libraries(pkddem_gravity_bench PRIVATE pkddem_core)
set_target_properties(pkddem_gravity_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY bench)
