# SPDX-License-Identifier: MIT
# Tube-tube contact (docs/contact.md): contact surfaces offset from the shell mid-surface, the
# closest-point narrow phase with the gap's linearisation, the pointwise contact laws and the
# contact rows' operators (ctrfe_contact_kernels); the FCL broad phase, two ShellSystems coupled by
# the condensed constraint function method, their static Newton solve and their dynamics with
# contact damping and friction (ctrfe_contact).
# ctrfe_contact_kernels (part of the device target): the contact surfaces, the narrow phase, the
# contact laws and the contact rows' operators, all on the execution layer; nothing host-only.
add_library(ctrfe_contact_kernels
  contact_surface.cpp
  narrow_phase.cpp
  contact_laws.cpp
  contact_rows.cpp
)
target_include_directories(ctrfe_contact_kernels PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ctrfe_contact_kernels PUBLIC ctrfe_numerics PRIVATE ctrfe_warnings)

if(CTRFE_DEVICE_ONLY)
  return()
endif()

# ctrfe_contact: the FCL broad phase, the tube pair's system, statics and dynamics.
add_library(ctrfe_contact
  broad_phase.cpp
  tube_pair_system.cpp
  tube_pair_static.cpp
  tube_pair_dynamics.cpp
)
target_include_directories(ctrfe_contact PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ctrfe_contact PUBLIC ctrfe_contact_kernels ctrfe_core ctrfe_kernels fcl
                                    PRIVATE ctrfe_warnings)
