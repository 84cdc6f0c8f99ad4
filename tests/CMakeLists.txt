find_package(GTest REQUIRED)

# Unit tests of the engine-free kernels.
add_executable(pkddem_unit_tests
  unit/test_vec3.cpp
  unit/test_ssdem_contact.cpp
  unit/test_ssdem_batch.cpp
  unit/test_ssdem_material.cpp
  unit/test_contact_history_store.cpp
  unit/test_multipole.cpp
  unit/test_local_expansion.cpp
  unit/test_gravity_tree.cpp
  unit/test_gravity_ewald.cpp
  unit/test_gravity_essential_tree.cpp
  unit/test_hard_sphere.cpp
  unit/test_hsdem_candidates.cpp
  unit/test_hsdem_drift.cpp
  unit/test_wall_geometry.cpp
  unit/test_ssdem_wall.cpp
  unit/test_wall_spec.cpp
  unit/test_wall_first_contact.cpp
  unit/test_mesh_surface.cpp
  unit/test_wall_tessellation.cpp)
target_link_libraries(pkddem_unit_tests PRIVATE pkddem_core GTest::gtest_main)
# The gravity kernels' versions side by side (simd_kernel.h: the resolver runs only the widest
# this CPU has): the gravity tree once more per version, each kernel built as that version
# alone, in a namespace of its own.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64"
   AND CMAKE_SYSTEM_NAME STREQUAL "Linux")
  foreach(version baseline:1 x86_64_v3:3 x86_64_v4:4)
    string(REPLACE ":" ";" version "${version}")
    list(GET version 0 name)
    list(GET version 1 only)
    pkddem_add_gravity_version(pkddem_gravity_${name} "${CMAKE_SOURCE_DIR}/src" ${only}
      pkddem_kernels_${name} unit/gravity_version_probe.cpp)
    target_include_directories(pkddem_gravity_${name} PRIVATE unit)
    target_link_libraries(pkddem_unit_tests PRIVATE pkddem_gravity_${name})
  endforeach()
  target_sources(pkddem_unit_tests PRIVATE unit/gravity_version_probe.cpp
    unit/test_gravity_kernel_versions.cpp)
endif()
target_compile_definitions(pkddem_unit_tests PRIVATE
  PKDDEM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
include(GoogleTest)
gtest_discover_tests(pkddem_unit_tests)

# Integration tests: real LAMMPS decks through bin/lmp, checked in Python.
set(PKDDEM_PY "${PKDDEM_VENV}/bin/python")
file(GLOB PKDDEM_INTEGRATION_TESTS RELATIVE "${CMAKE_CURRENT_SOURCE_DIR}/integration"
     "${CMAKE_CURRENT_SOURCE_DIR}/integration/test_*.py")
foreach(script ${PKDDEM_INTEGRATION_TESTS})
  get_filename_component(name "${script}" NAME_WE)
  add_test(NAME integration.${name}
           COMMAND "${PKDDEM_PY}" "${CMAKE_CURRENT_SOURCE_DIR}/integration/${script}")
  set_tests_properties(integration.${name} PROPERTIES
    ENVIRONMENT "PKDDEM_ROOT=${CMAKE_SOURCE_DIR};PKDDEM_BUILD=${CMAKE_BINARY_DIR}"
    SKIP_RETURN_CODE 77    # pkdtest.SKIP: a test that could not run here shows as skipped
    TIMEOUT 1800)
endforeach()
# The hopper runs on 2 MPI ranks for minutes, and MPICH's ranks spin while they wait: on a
# 2-core machine a test run beside it under ctest -j2 slowed 10-20x (the python example, 7 s
# alone, passed its 120 s guard in some clean-clone runs and not in others). Declared as using
# two processors, it runs alone.
set_tests_properties(integration.test_hopper PROPERTIES PROCESSORS 2)
