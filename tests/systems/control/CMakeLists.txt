foreach(block symmetric_pseudo_inverse mass_matrix_factorization task_hierarchy_solver
              implicit_function_task_law cartesian_tangent_task_law cartesian_task_law
              posture_task_law mode_switch operator_hand_law)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${block}_test.cpp)
    dac_add_test(test_${block} SOURCES ${block}_test.cpp LIBS dac::control)
  endif()
endforeach()
# The tests' single-task operational-space reference (eq. 12–14, 18): its own test, and the
# oracle of TaskHierarchySolver's single-level property.
dac_add_test(test_operational_space_reference
             SOURCES operational_space_reference_test.cpp operational_space_reference.cpp
             LIBS dac::control)
target_sources(test_task_hierarchy_solver PRIVATE operational_space_reference.cpp)
# The framework blocks: tests drive them in diagrams with RobotModel-based plants (dac::multibody),
# the Simulator (dac::analysis), primitives (loggers) and the metaball field block
# (dac::constraint_blocks) for whole controller ticks.
foreach(block field_at_tool field_at_tool_sampler implicit_function_task cartesian_tangent_task
              cartesian_task posture_task task_hierarchy constraint_mode_switch
              hands_on_controller operator_hand)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${block}_test.cpp)
    dac_add_test(test_${block} SOURCES ${block}_test.cpp
                 LIBS dac::control dac::analysis dac::primitives dac::constraint_blocks
                      dac::multibody)
  endif()
endforeach()
