# SPDX-License-Identifier: MIT
include(GoogleTest)

# ctrfe_add_test(NAME SOURCES... LIBS ...): one GoogleTest program, its cases registered with ctest.
function(ctrfe_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest_main ctrfe_warnings)
  target_compile_definitions(${name} PRIVATE CTRFE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             CTRFE_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

# The device target's tests: in every build, the Kokkos one included (which runs them on Kokkos
# Views and dispatches). The checked device is the native backend's, so its tests are native only,
# as are the tests that need host-only code (static Newton, the time integrator).
set(native_only "")
if(CTRFE_BACKEND STREQUAL "native")
  set(native_only core/test_device_memory.cpp)
endif()
ctrfe_add_test(test_exec SOURCES core/test_view.cpp core/test_parallel.cpp core/test_profiling.cpp
                                ${native_only} support/kernel_allocation_guard.cpp
               LIBS ctrfe_exec)

# Bounds checks are a compile-time switch: a program of its own, on the execution layer alone (the
# View template compiled two ways in one program would break the one-definition rule).
ctrfe_add_test(test_view_bounds SOURCES core/test_view_bounds.cpp LIBS ctrfe_exec)
target_compile_definitions(test_view_bounds PRIVATE CTRFE_BOUNDS_CHECK=1)

ctrfe_add_test(test_mesh SOURCES mesh/test_tube_mesh.cpp LIBS ctrfe_numerics)
set(native_only "")
if(CTRFE_BACKEND STREQUAL "native")
  set(native_only solvers/test_sparse_direct.cpp solvers/test_checked_device_solvers.cpp)
endif()
# ctrfe_direct is the tests' host reference (direct solutions), not part of the device target.
ctrfe_add_test(test_solvers
               SOURCES solvers/test_krylov.cpp solvers/test_preconditioners.cpp
                       solvers/test_two_level.cpp solvers/test_block_columns.cpp
                       solvers/test_pipelined_cg.cpp ${native_only}
                       support/kernel_allocation_guard.cpp
               LIBS ctrfe_numerics ctrfe_direct)
set(native_only "")
if(CTRFE_BACKEND STREQUAL "native")
  set(native_only shell/test_rod_coarse_space.cpp shell/test_shell_dynamics.cpp
                  shell/test_checked_device_shell.cpp)
endif()
ctrfe_add_test(test_shell SOURCES shell/test_mitc4.cpp shell/test_shell_system.cpp
                              shell/test_mitc6.cpp shell/test_rigid_tube.cpp shell/test_patch.cpp
                              ${native_only} support/kernel_allocation_guard.cpp
               LIBS ctrfe_shell)
if(CTRFE_BACKEND STREQUAL "native")
  target_link_libraries(test_shell PRIVATE ctrfe_kernels)
endif()
ctrfe_add_test(test_contact_kernels
               SOURCES contact/test_contact_surface.cpp contact/test_contact_laws.cpp
                       support/kernel_allocation_guard.cpp
               LIBS ctrfe_contact_kernels)

# What the device target computes on fixed problems, printed (support/backend_fingerprint.cpp):
# a Kokkos build compares its own with the native build's named by CTRFE_NATIVE_BUILD_DIR.
add_executable(backend_fingerprint support/backend_fingerprint.cpp)
target_link_libraries(backend_fingerprint PRIVATE ctrfe_device ctrfe_warnings)
set(CTRFE_NATIVE_BUILD_DIR "" CACHE PATH
    "A native build whose backend_fingerprint the Kokkos build's BackendAgreement test compares")
if(CTRFE_BACKEND STREQUAL "kokkos" AND CTRFE_NATIVE_BUILD_DIR)
  find_program(CTRFE_PYTHON NAMES python3 REQUIRED)
  add_test(NAME BackendAgreement
           COMMAND ${CTRFE_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/support/compare_fingerprints.py
                   ${CTRFE_NATIVE_BUILD_DIR}/tests/backend_fingerprint
                   $<TARGET_FILE:backend_fingerprint>)
endif()

if(CTRFE_DEVICE_ONLY)
  return()
endif()

# Kernels that must not compile: each CASE of compile_fail/kernel_captures.cpp is a target outside
# `all`, and its test builds it and passes when the compiler stops with the expected message.
set(capture_cases
    "1|a kernel captures only DeviceSpace Views and plain values"
    "2|a kernel captures only DeviceSpace Views and plain values"
    "3|a kernel captures only DeviceSpace Views and plain values"
    "4|a kernel may not capture a HostSpace View"
    "5|a dispatch takes a kernel written as CTRFE_LAMBDA"
    "6|this[^ ]+ was not captured"
    "7|[^A-Za-z_]a[^A-Za-z_ ]+ is not captured")
foreach(entry IN LISTS capture_cases)
  string(FIND "${entry}" "|" bar)
  string(SUBSTRING "${entry}" 0 ${bar} case)
  math(EXPR rest "${bar} + 1")
  string(SUBSTRING "${entry}" ${rest} -1 expected)
  set(target compile_fail_capture_${case})
  add_executable(${target} EXCLUDE_FROM_ALL core/compile_fail/kernel_captures.cpp)
  target_link_libraries(${target} PRIVATE ctrfe_exec)
  target_compile_definitions(${target} PRIVATE CASE=${case})
  add_test(NAME CompileFail.KernelCapture${case}
           COMMAND ${CMAKE_COMMAND} --build ${PROJECT_BINARY_DIR} --target ${target})
  set_tests_properties(CompileFail.KernelCapture${case} PROPERTIES
                       PASS_REGULAR_EXPRESSION "${expected}" RESOURCE_LOCK build_tree TIMEOUT 300)
endforeach()
ctrfe_add_test(test_kinematic
               SOURCES kinematic/test_twist_bvp.cpp kinematic/test_closed_form.cpp
                       kinematic/test_thresholds.cpp kinematic/test_robots.cpp
                       kinematic/test_backbone.cpp
               LIBS ctrfe_drivers ctrfe_io)
ctrfe_add_test(test_io SOURCES io/test_scene_loader.cpp io/test_shell_mesh_plan.cpp
                              io/test_results_writer.cpp
                              io/test_xdmf_writer.cpp io/test_safe_files.cpp
               LIBS ctrfe_io ctrfe_drivers)
ctrfe_add_test(test_cli SOURCES apps/test_cli.cpp apps/test_cli_safety.cpp LIBS ctrfe_io)
add_dependencies(test_cli ctrfe)
target_compile_definitions(test_cli PRIVATE CTRFE_EXE="$<TARGET_FILE:ctrfe>"
                                            CTRFE_PYTHON="${CTRFE_PYTHON}")
ctrfe_add_test(test_scene_fuzz SOURCES apps/test_scene_fuzz.cpp
               LIBS ctrfe_io tomlplusplus::tomlplusplus)
add_dependencies(test_scene_fuzz ctrfe)
target_compile_definitions(test_scene_fuzz PRIVATE CTRFE_EXE="$<TARGET_FILE:ctrfe>")
ctrfe_add_test(test_verification SOURCES verification/test_verification_suite.cpp
               LIBS ctrfe_verification)
ctrfe_add_test(test_verification_meshes SOURCES verification/test_benchmark_meshes.cpp
               LIBS ctrfe_verification)
ctrfe_add_test(test_drivers SOURCES drivers/test_robot_assembly.cpp drivers/test_robot_turn.cpp
  drivers/test_robot_actuation.cpp
               LIBS ctrfe_drivers ctrfe_io ctrfe_verification)
ctrfe_add_test(test_newton SOURCES solvers/test_newton.cpp solvers/test_increment_control.cpp
               LIBS ctrfe_core)
ctrfe_add_test(test_dynamics SOURCES dynamics/test_integrators.cpp
               dynamics/test_friction_and_barrier.cpp LIBS ctrfe_core)
ctrfe_add_test(test_contact
               SOURCES contact/test_broad_phase.cpp contact/test_narrow_phase.cpp
                       contact/test_tube_pair.cpp contact/test_tube_pair_solvers.cpp
                       contact/test_tube_contact_mechanics.cpp contact/test_tube_pair_dynamics.cpp
                       contact/test_checked_device_contact.cpp
               LIBS ctrfe_contact ctrfe_kernels ctrfe_verification)
