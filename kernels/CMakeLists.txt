# SPDX-License-Identifier: MIT
# ctrfe_shell (part of the device target): batched element kernels (MITC shells), the shell
# system and mass built on them, the rod coarse space and the shell's second-order system.
add_library(ctrfe_shell
  shell/shell_system.cpp
  shell/rod_coarse_space.cpp
  shell/shell_mass.cpp shell/shell_dynamics.cpp
)
target_include_directories(ctrfe_shell PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ctrfe_shell PUBLIC ctrfe_numerics PRIVATE ctrfe_warnings)

if(CTRFE_DEVICE_ONLY)
  return()
endif()

# ctrfe_kernels: the shell statics (Newton with the direct fallback) and the one-tube run driver.
add_library(ctrfe_kernels
  shell/static_solver.cpp
)
target_include_directories(ctrfe_kernels PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ctrfe_kernels PUBLIC ctrfe_shell ctrfe_core PRIVATE ctrfe_warnings)
