# dac::multibody — URDF (urdfdom) → robot model with its own kinematics and dynamics recursions;
# shipped models in models/; the RobotSystem base (the robot's ports), the MultibodyPlant and
# RobotDynamicsEvaluator blocks on top of it. No Simbody here: plain C++20 (NDEBUG in Release).
dac_add_library(multibody
  SOURCES robot_model.cpp internal/urdf_spec.cpp robot_system.cpp multibody_plant.cpp
          robot_dynamics_evaluator.cpp
  DEPS Eigen3::Eigen dac::framework
  PRIVATE_DEPS ${urdfdom_LIBRARIES})
target_include_directories(dac_multibody SYSTEM PRIVATE ${urdfdom_INCLUDE_DIRS})

# dac::simbody — the same robots as Simbody trees, and the SimbodyPlant (optional: DAC_WITH_SIMBODY).
if(DAC_WITH_SIMBODY)
  add_subdirectory(simbody)
endif()
