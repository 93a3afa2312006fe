# SPDX-License-Identifier: MIT
# The run drivers (DESIGN.md section 8): a scene in, a RunResult out, one per fidelity. They sit
# above the model libraries (the kinematic model in core/, the shell kernels, contact) and below
# the command line, which adds files, checkpoints and progress.
add_library(ctrfe_drivers
  kinematic_run.cpp
  shell_run.cpp
  robot_assembly.cpp
  robot_turn.cpp
  robot_actuation.cpp
  robot_run.cpp
  actuation_schedule.cpp
  section_frame.cpp
)
target_include_directories(ctrfe_drivers PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ctrfe_drivers PUBLIC ctrfe_contact ctrfe_kernels ctrfe_core PRIVATE ctrfe_warnings)
