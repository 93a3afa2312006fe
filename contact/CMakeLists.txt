# SPDX-License-Identifier: MIT
# ctrfe_contact: tube-tube contact, stage 1 (docs/contact.md): contact surfaces offset from the shell
# mid-surface, FCL broad phase (with a brute-force reference), closest-point narrow phase with the
# gap's linearisation, and the pointwise contact laws. Stage 2: two ShellSystems coupled by the
# condensed constraint function method (tube_pair_system) and their static Newton solve
# (tube_pair_static), hence ctrfe_kernels. Stage 3: the pair with each tube's mass as one
# second-order system for the time integrators, with contact damping and friction (tube_pair_dynamics).
add_library(ctrfe_contact
  contact_surface.cpp
  broad_phase.cpp
  narrow_phase.cpp
  contact_laws.cpp
  contact_rows.cpp
  tube_pair_system.cpp
  tube_pair_static.cpp
  tube_pair_setup.cpp
  tube_pair_dynamics.cpp
  tube_pair_dynamic_cases.cpp
)
target_include_directories(ctrfe_contact PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ctrfe_contact PUBLIC ctrfe_core ctrfe_kernels fcl PRIVATE ctrfe_warnings)
