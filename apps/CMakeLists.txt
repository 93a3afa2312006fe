# SPDX-License-Identifier: MIT
add_subdirectory(drivers)
add_subdirectory(verification)
add_executable(ctrfe
  main.cpp
  run_command.cpp
  plot_command.cpp
  verify_command.cpp
  robot_checkpoint.cpp
  shell_checkpoint.cpp
  exit_status.cpp
  interrupt.cpp
)
target_link_libraries(ctrfe PRIVATE ctrfe_drivers ctrfe_verification ctrfe_io ctrfe_core CLI11::CLI11
                                    ctrfe_warnings)
# The plotter script and the interpreter that has matplotlib and h5py; the script is looked up
# beside the executable first (build tree), then in the source tree.
configure_file(plot_twist.py ${CMAKE_CURRENT_BINARY_DIR}/plot_twist.py COPYONLY)
target_compile_definitions(ctrfe PRIVATE
  CTRFE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  CTRFE_PYTHON="${CTRFE_PYTHON}"
  CTRFE_PLOT_SCRIPT_SOURCE="${CMAKE_CURRENT_SOURCE_DIR}/plot_twist.py")
