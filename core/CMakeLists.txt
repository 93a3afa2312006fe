# SPDX-License-Identifier: MIT
# The device target (docs/execution.md, "The device target") is ctrfe_exec, ctrfe_numerics and
# kernels/'s ctrfe_shell: the kernels, operators and solvers, nothing host-only (no CHOLMOD, no
# kinematic model, no run drivers, no FCL, HDF5 or TOML). A Kokkos build (CTRFE_BACKEND=kokkos)
# compiles it alone.

# ctrfe_exec: the execution layer alone (spaces, Views, dispatch, profiling).
add_library(ctrfe_exec exec/execution_space.cpp exec/memory_space.cpp exec/parallel.cpp
                       exec/profiling.cpp exec/thread_pool.cpp)
target_include_directories(ctrfe_exec PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ctrfe_exec PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX PRIVATE ctrfe_warnings)
if(CTRFE_BOUNDS_CHECK)
  target_compile_definitions(ctrfe_exec PUBLIC CTRFE_BOUNDS_CHECK=1)
endif()
if(CTRFE_BACKEND STREQUAL "kokkos")
  target_compile_definitions(ctrfe_exec PUBLIC CTRFE_KOKKOS=1)
  target_link_libraries(ctrfe_exec PUBLIC ctrfe_kokkos)
endif()

# ctrfe_numerics: Krylov solvers, preconditioners, the two-level method, tube meshes and the
# time-stepping schemes, all on the execution layer.
add_library(ctrfe_numerics
  mesh/tube_mesh.cpp mesh/faceting.cpp
  solvers/krylov.cpp
  solvers/preconditioners.cpp
  solvers/block_columns.cpp
  solvers/two_level.cpp
  dynamics/second_order_system.cpp dynamics/schemes.cpp dynamics/effective_operator.cpp
)
target_include_directories(ctrfe_numerics PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ctrfe_numerics PUBLIC ctrfe_exec PRIVATE ctrfe_warnings)

# ctrfe_direct: sparse direct solvers, CHOLMOD (SuiteSparse) behind solvers/sparse_direct.cpp
# only (its headers stay private). Host only; the Kokkos build's tests use it as a reference.
add_library(ctrfe_direct solvers/sparse_direct.cpp)
target_include_directories(ctrfe_direct PUBLIC ${PROJECT_SOURCE_DIR})
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
target_include_directories(ctrfe_direct SYSTEM PRIVATE ${CHOLMOD_INCLUDE_DIR})
target_link_libraries(ctrfe_direct PUBLIC ctrfe_numerics PRIVATE ${CHOLMOD_LIBRARY} ctrfe_warnings)

if(CTRFE_DEVICE_ONLY)
  return()
endif()

# ctrfe_core: model data, the kinematic model and the time integrator (with its direct fallback).
add_library(ctrfe_core
  model/run_result.cpp
  model/run_estimate.cpp
  model/shell_mesh_plan.cpp
  kinematic/tube_set.cpp
  kinematic/twist_bvp.cpp
  kinematic/branch_tracer.cpp
  kinematic/two_tube_scalar.cpp
  kinematic/backbone.cpp
  solvers/newton.cpp solvers/increment_control.cpp
  dynamics/time_integrator.cpp dynamics/reference_systems.cpp
)
target_include_directories(ctrfe_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ctrfe_core PUBLIC ctrfe_numerics ctrfe_direct PRIVATE ctrfe_warnings)
target_compile_definitions(ctrfe_core PUBLIC CTRFE_VERSION="${PROJECT_VERSION}")
