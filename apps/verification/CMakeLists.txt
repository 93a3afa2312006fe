# SPDX-License-Identifier: MIT
# ctrfe_verification: the verification suite's cases, shared by `ctrfe verify` and the tests.
add_library(ctrfe_verification
  verification.cpp
  suite.cpp
  registry.cpp
  cases/linear_shells.cpp
  cases/cantilever_strips.cpp
  benchmark_meshes.cpp
  cases/hemisphere.cpp
  cases/pull_out.cpp
  cases/tubes.cpp
  cases/dynamics.cpp
  cases/shell_dynamics.cpp
  cases/contact.cpp
  tube_pair_setup.cpp
  tube_pair_dynamic_cases.cpp
)
target_include_directories(ctrfe_verification PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ctrfe_verification PUBLIC ctrfe_drivers ctrfe_kernels ctrfe_io ctrfe_contact
                      PRIVATE ctrfe_warnings)
