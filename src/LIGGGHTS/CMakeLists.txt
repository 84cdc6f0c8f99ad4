# pkddem-liggghts: LIGGGHTS 3.8 (Debian's liggghts + libliggghts-dev, Open MPI) with pkddem's
# styles. A project of its own, configured with Debian's Open MPI wrapper as the compiler, so that
# no part of it sees the MPICH wheel that the LAMMPS plugin is built on:
#   cmake -S src/LIGGGHTS -B build/liggghts -G Ninja -DCMAKE_CXX_COMPILER=/usr/bin/mpicxx
# (the top-level CMakeLists.txt does this as target pkddem-liggghts when LIGGGHTS is present).
cmake_minimum_required(VERSION 3.20)
if(NOT CMAKE_CXX_COMPILER)
  set(CMAKE_CXX_COMPILER /usr/bin/mpicxx)
endif()
project(pkddem_liggghts VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_path(LIGGGHTS_INCLUDE_DIR lammps.h PATHS /usr/include/liggghts NO_DEFAULT_PATH REQUIRED)
find_library(LIGGGHTS_LIBRARY NAMES liggghts REQUIRED)
set(PKDDEM_SRC "${CMAKE_CURRENT_SOURCE_DIR}/..")

# The engine-free kernels, compiled again here with this project's compiler: they use no MPI and
# no engine type, so the LAMMPS plugin and this launcher share every line of physics.
include("${PKDDEM_SRC}/../cmake/PkddemCore.cmake")
pkddem_add_core(pkddem_core_liggghts "${PKDDEM_SRC}")

# The adapters, the LAMMPS plugin's own sources compiled for LIGGGHTS (PKDDEM_LIGGGHTS: their
# engine differences are in USER-PKDDEM/engine/, whose engine_compat.h then takes
# liggghts_compat.h), and the launcher that registers them (from USER-PKDDEM/pkddem_styles.h).
add_executable(pkddem-liggghts
  main.cpp
  ${PKDDEM_SRC}/USER-PKDDEM/pair_ssdem.cpp
  ${PKDDEM_SRC}/USER-PKDDEM/fix_ssdem_state.cpp
  ${PKDDEM_SRC}/USER-PKDDEM/fix_wall_pkd.cpp
  ${PKDDEM_SRC}/USER-PKDDEM/fix_gravity_tree.cpp
  ${PKDDEM_SRC}/USER-PKDDEM/fix_hsdem.cpp
  ${PKDDEM_SRC}/USER-PKDDEM/compute_wall_pkd_atom.cpp)
target_include_directories(pkddem-liggghts PRIVATE ${PKDDEM_SRC}/USER-PKDDEM ${LIGGGHTS_INCLUDE_DIR})
target_compile_definitions(pkddem-liggghts PRIVATE PKDDEM_LIGGGHTS=1
  PKDDEM_VERSION="${PROJECT_VERSION}" OMPI_SKIP_MPICXX)
# LIGGGHTS's headers are old code: keep its warnings out, ours in
target_compile_options(pkddem-liggghts PRIVATE -Wall -Wextra -Wno-unused-parameter)
target_link_libraries(pkddem-liggghts PRIVATE pkddem_core_liggghts ${LIGGGHTS_LIBRARY})
