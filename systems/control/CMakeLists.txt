# dac_control: the control math (the task hierarchy, the task laws, the hands-on mode switch and
# the simulated operator) and the framework blocks built on it; the hands-on controller is a
# diagram of those blocks.
dac_add_library(control
  SOURCES
    cartesian_tangent_task_law.cpp
    cartesian_task_law.cpp
    implicit_function_task_law.cpp
    mass_matrix_factorization.cpp
    mode_switch.cpp
    operator_hand_law.cpp
    posture_task_law.cpp
    symmetric_pseudo_inverse.cpp
    task_hierarchy_solver.cpp
    field_at_tool.cpp
    field_at_tool_sampler.cpp
    implicit_function_task.cpp
    cartesian_tangent_task.cpp
    cartesian_task.cpp
    posture_task.cpp
    task_hierarchy.cpp
    constraint_mode_switch.cpp
    hands_on_controller.cpp
    operator_hand.cpp
  DEPS Eigen3::Eigen dac::framework dac::primitives dac::constraints)
