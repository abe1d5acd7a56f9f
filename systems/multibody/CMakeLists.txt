# TinyXML, urdfdom's own XML parser (its public header includes it): PerturbUrdfInertials edits
# the URDF as an XML tree with it.
find_path(DAC_TINYXML_INCLUDE_DIR tinyxml.h REQUIRED)
find_library(DAC_TINYXML_LIBRARY tinyxml REQUIRED)

# dac::multibody — URDF (urdfdom) → robot model with its own kinematics and dynamics recursions;
# shipped models in models/; the RobotSystem base (the robot's ports), the MultibodyPlant,
# RobotDynamicsEvaluator and JointFriction blocks on top of it, and PerturbUrdfInertials. No
# Simbody here: plain C++20 (NDEBUG in Release).
dac_add_library(multibody
  SOURCES robot_model.cpp internal/urdf_spec.cpp robot_system.cpp simulated_robot.cpp multibody_plant.cpp
          robot_dynamics_evaluator.cpp joint_friction.cpp urdf_perturbation.cpp
  DEPS Eigen3::Eigen dac::framework
  PRIVATE_DEPS ${urdfdom_LIBRARIES} ${DAC_TINYXML_LIBRARY})
target_include_directories(dac_multibody SYSTEM PRIVATE ${urdfdom_INCLUDE_DIRS}
                                                        ${DAC_TINYXML_INCLUDE_DIR})

# dac::simbody — the same robots as Simbody trees, and the SimbodyPlant (optional: DAC_WITH_SIMBODY).
if(DAC_WITH_SIMBODY)
  add_subdirectory(simbody)
endif()
