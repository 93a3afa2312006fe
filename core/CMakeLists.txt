# SPDX-License-Identifier: MIT
# ctrfe_exec: the execution layer alone (spaces, Views, dispatch, profiling): no Eigen beyond its
# headers, nothing host-only.
add_library(ctrfe_exec exec/execution_space.cpp exec/memory_space.cpp exec/parallel.cpp
                       exec/profiling.cpp)
target_include_directories(ctrfe_exec PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ctrfe_exec PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX PRIVATE ctrfe_warnings)
if(CTRFE_BOUNDS_CHECK)
  target_compile_definitions(ctrfe_exec PUBLIC CTRFE_BOUNDS_CHECK=1)
endif()

# ctrfe_core: model data, solvers and the kinematic model.
add_library(ctrfe_core
  model/run_result.cpp
  model/run_estimate.cpp
  kinematic/tube_set.cpp
  kinematic/twist_bvp.cpp
  kinematic/branch_tracer.cpp
  kinematic/two_tube_scalar.cpp
  kinematic/backbone.cpp
  kinematic/kinematic_solver.cpp
  mesh/tube_mesh.cpp
  solvers/krylov.cpp
  solvers/preconditioners.cpp
  solvers/sparse_direct.cpp
  solvers/two_level.cpp
  dynamics/second_order_system.cpp dynamics/schemes.cpp dynamics/effective_operator.cpp
  dynamics/time_integrator.cpp dynamics/reference_systems.cpp
)
target_include_directories(ctrfe_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ctrfe_core PUBLIC ctrfe_exec PRIVATE ctrfe_warnings)
# CHOLMOD (SuiteSparse) behind solvers/sparse_direct.cpp only: its headers stay private.
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
target_include_directories(ctrfe_core SYSTEM PRIVATE ${CHOLMOD_INCLUDE_DIR})
target_link_libraries(ctrfe_core PRIVATE ${CHOLMOD_LIBRARY})
target_compile_definitions(ctrfe_core PUBLIC CTRFE_VERSION="${PROJECT_VERSION}")
