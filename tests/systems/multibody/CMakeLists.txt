# RobotModel against Simbody's operators on the same URDF (dac::simbody).
if(TARGET dac_simbody)
  dac_add_test(test_robot_model SOURCES robot_model_test.cpp LIBS dac::multibody dac::simbody)
endif()
dac_add_test(test_robot_model_allocation SOURCES robot_model_allocation_test.cpp LIBS dac::multibody)
dac_add_test(test_urdf_spec SOURCES urdf_spec_test.cpp LIBS dac::multibody)
dac_add_test(test_urdf_perturbation SOURCES urdf_perturbation_test.cpp LIBS dac::multibody)
dac_add_test(test_joint_friction SOURCES joint_friction_test.cpp LIBS dac::multibody)
if(TARGET dac_inspect_model)
  find_package(nlohmann_json REQUIRED)
  dac_add_test(test_inspect_model SOURCES inspect_model_test.cpp LIBS nlohmann_json::nlohmann_json)
  target_compile_definitions(test_inspect_model PRIVATE
                             DAC_INSPECT_MODEL="$<TARGET_FILE:dac_inspect_model>")
  add_dependencies(test_inspect_model dac_inspect_model)
endif()
dac_add_test(test_multibody_plant SOURCES multibody_plant_test.cpp
             LIBS dac::analysis dac::primitives dac::multibody)
# SimulatedRobot's contract on MultibodyPlant and, with Simbody, on SimbodyPlant.
if(TARGET dac_simbody)
  dac_add_test(test_simulated_robot SOURCES simulated_robot_test.cpp
               LIBS dac::primitives dac::multibody dac::simbody)
  target_compile_definitions(test_simulated_robot PRIVATE DAC_TEST_WITH_SIMBODY=1)
else()
  dac_add_test(test_simulated_robot SOURCES simulated_robot_test.cpp
               LIBS dac::primitives dac::multibody)
endif()
dac_add_test(test_robot_dynamics_evaluator SOURCES robot_dynamics_evaluator_test.cpp
             LIBS dac::multibody)
# RobotSystem's ports, shared by MultibodyPlant and FriRobot (constructed only, never opened).
dac_add_test(test_robot_system SOURCES robot_system_test.cpp LIBS dac::multibody dac::hardware)

if(TARGET dac_simbody)
  add_subdirectory(simbody)
endif()
