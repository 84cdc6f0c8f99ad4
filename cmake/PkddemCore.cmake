# The gravity tree's sources (in src/USER-PKDDEM/core/): multipole.cpp, and those with
# vectorised loops, built with pkddem_vector_options: no errno from sqrt and no FP traps
# (nothing reads either), so loops with masked lanes vectorise; -fopenmp-simd honours
# "omp simd" hints only (no OpenMP).
set(pkddem_gravity_vector_sources gravity_kernels.cpp gravity_tree_build.cpp gravity_walk.cpp
  gravity_essential_tree.cpp gravity_reference.cpp gravity_ewald.cpp local_expansion.cpp)
set(pkddem_vector_options -fno-math-errno -fno-trapping-math -fopenmp-simd)

# pkddem_add_core(TARGET SRC): the engine-free kernels (src/USER-PKDDEM/core/) as a static
# library, for the LAMMPS plugin (CMakeLists.txt) and for pkddem-liggghts (src/LIGGGHTS/), so
# that both are built from one list with the same options.
function(pkddem_add_core target src)
  set(core "${src}/USER-PKDDEM/core")
  add_library(${target} STATIC
    ${core}/ssdem_contact.cpp
    ${core}/ssdem_batch.cpp
    ${core}/ssdem_batch_dispatch.cpp
    ${core}/ssdem_material.cpp
    ${core}/contact_history_store.cpp
    ${core}/ssdem_contact_slots.cpp
    ${core}/multipole.cpp
    ${core}/local_expansion.cpp
    ${core}/gravity_kernels.cpp
    ${core}/gravity_tree_build.cpp
    ${core}/gravity_walk.cpp
    ${core}/gravity_essential_tree.cpp
    ${core}/gravity_reference.cpp
    ${core}/gravity_ewald.cpp
    ${core}/hard_sphere.cpp
    ${core}/hsdem_candidates.cpp
    ${core}/hsdem_drift.cpp
    ${core}/wall_geometry.cpp
    ${core}/wall_spec.cpp
    ${core}/wall_motion.cpp
    ${core}/stl_file.cpp
    ${core}/wall_first_contact.cpp
    ${core}/mesh_surface.cpp
    ${core}/wall_tessellation.cpp)
  target_include_directories(${target} PUBLIC "${src}/USER-PKDDEM")
  target_compile_options(${target} PRIVATE -Wall -Wextra)
  # The batched contact law as the vectorised kernels, and no fused multiply-adds: each build
  # gives the scalar law's results. It also keeps loads out of conditional blocks
  # (-fno-tree-sink): a load sunk under a select would need a masked gather, which AVX2 lacks.
  set(batch_options ${pkddem_vector_options} -ffp-contract=off)
  set(gather_options "")
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")    # (GCC's own options)
    list(APPEND batch_options -fno-tree-sink)
    # GCC's generic tuning emulates gathers with scalar loads; the "-gather" builds use the
    # gather instructions, faster on some CPUs (an Intel Xeon measured) and slower on others
    # (an AMD EPYC): the dispatcher times both (docs/pair_ssdem.md).
    set(gather_options -mtune-ctrl=use_gather_2parts,use_gather_4parts,use_gather)
  endif()
  list(TRANSFORM pkddem_gravity_vector_sources PREPEND "${core}/" OUTPUT_VARIABLE gravity_vector)
  set_source_files_properties(${gravity_vector}
    PROPERTIES COMPILE_OPTIONS "${pkddem_vector_options}")
  set_source_files_properties(${core}/ssdem_batch.cpp PROPERTIES COMPILE_OPTIONS "${batch_options}")
  # The batched contact law once more for each wider x86 instruction set, with scalar loads and
  # with gathers; the dispatcher picks the widest set this CPU runs, and of its two builds the
  # faster here.
  if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
    foreach(build x86-64-v3 x86-64-v3-gather x86-64-v4 x86-64-v4-gather)
      string(REPLACE "-gather" "" isa ${build})
      string(REPLACE "-" "_" build_name ${build})
      set(options -Wall -Wextra -march=${isa})
      set(definitions PKDDEM_BATCH_ISA=${build_name})
      if(build MATCHES "-gather$")
        list(APPEND options ${gather_options})
        list(APPEND definitions PKDDEM_BATCH_GATHER=1)
      endif()
      add_library(${target}_batch_${build_name} OBJECT ${core}/ssdem_batch.cpp)
      target_include_directories(${target}_batch_${build_name} PRIVATE "${src}/USER-PKDDEM")
      target_compile_definitions(${target}_batch_${build_name} PRIVATE ${definitions})
      target_compile_options(${target}_batch_${build_name} PRIVATE ${options})
      set_target_properties(${target}_batch_${build_name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
      target_sources(${target} PRIVATE $<TARGET_OBJECTS:${target}_batch_${build_name}>)
    endforeach()
    target_compile_definitions(${target} PRIVATE PKDDEM_BATCH_X86=1)
  endif()
endfunction()

# pkddem_add_gravity_version(TARGET SRC ONLY NAMESPACE [SOURCES...]): the gravity tree once
# more, as an object library for a test, with each kernel built as one version alone
# (simd_kernel.h's PKDDEM_KERNEL_ONLY: 1 the baseline, 3 x86-64-v3, 4 x86-64-v4) and all of it
# in namespace NAMESPACE instead of pkddem (a macro renames it), so it links beside the core:
# a test runs there the versions this CPU's resolver does not pick. SOURCES (the test's own)
# are compiled the same way. The options are the core's, so each version is its clone.
function(pkddem_add_gravity_version target src only namespace)
  set(core "${src}/USER-PKDDEM/core")
  list(TRANSFORM pkddem_gravity_vector_sources PREPEND "${core}/" OUTPUT_VARIABLE gravity_vector)
  add_library(${target} OBJECT ${core}/multipole.cpp ${gravity_vector} ${ARGN})
  target_include_directories(${target} PRIVATE "${src}/USER-PKDDEM")
  target_compile_definitions(${target} PRIVATE PKDDEM_KERNEL_ONLY=${only} pkddem=${namespace})
  target_compile_options(${target} PRIVATE -Wall -Wextra)
  set_source_files_properties(${gravity_vector} TARGET_DIRECTORY ${target}
    PROPERTIES COMPILE_OPTIONS "${pkddem_vector_options}")
endfunction()
