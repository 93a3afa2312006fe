# SPDX-License-Identifier: MIT
# ctrfe_io: scene files (TOML) in, results (HDF5) out.
add_library(ctrfe_io
  scene_loader.cpp
  results_writer.cpp
  xdmf_writer.cpp
  verification_scene.cpp
  safe_output.cpp
  input_file.cpp
)
target_link_libraries(ctrfe_io PUBLIC ctrfe_core
                               PRIVATE tomlplusplus::tomlplusplus ${HDF5_C_LIBRARIES} ctrfe_warnings)
target_include_directories(ctrfe_io SYSTEM PRIVATE ${HDF5_C_INCLUDE_DIRS})
target_compile_definitions(ctrfe_io PRIVATE ${HDF5_C_DEFINITIONS})
