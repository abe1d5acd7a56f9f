# dac::multibody — URDF (urdfdom) → Simbody robot model; shipped models in models/; the
# MultibodyPlant and RobotDynamicsEvaluator blocks on top of it (no Simbody in their sources).
# robot_model.cpp includes Simbody: C++17 and without NDEBUG (systems/README.md). Without NDEBUG Eigen's
# asserts would be on in that file too; EIGEN_NO_DEBUG turns them off again outside Debug builds
# (Eigen's class layout does not depend on it).
dac_simbody_sources(${CMAKE_CURRENT_SOURCE_DIR}/robot_model.cpp)
set_property(SOURCE ${CMAKE_CURRENT_SOURCE_DIR}/robot_model.cpp APPEND PROPERTY
             COMPILE_DEFINITIONS $<$<NOT:$<CONFIG:Debug>>:EIGEN_NO_DEBUG>)
dac_add_library(multibody
  SOURCES robot_model.cpp internal/urdf_spec.cpp multibody_plant.cpp robot_dynamics_evaluator.cpp
  DEPS Eigen3::Eigen dac::framework
  PRIVATE_DEPS ${Simbody_LIBRARIES} ${urdfdom_LIBRARIES})
target_include_directories(dac_multibody SYSTEM PRIVATE ${Simbody_INCLUDE_DIR} ${urdfdom_INCLUDE_DIRS})
