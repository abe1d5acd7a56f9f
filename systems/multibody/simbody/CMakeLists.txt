# dac::simbody — a RobotModel's robot as a Simbody MobilizedBody tree built from the same parsed
# URDF (SimbodyModel: Simbody's own operators and forward dynamics), and the SimbodyPlant block
# that integrates it. The only library that links Simbody.
# simbody_model.cpp includes Simbody: C++17 and without NDEBUG (systems/README.md). Without NDEBUG
# Eigen's asserts would be on in that file too; EIGEN_NO_DEBUG turns them off again outside Debug
# builds (Eigen's class layout does not depend on it). simbody_plant.cpp sees no Simbody type: C++20.
dac_simbody_sources(${CMAKE_CURRENT_SOURCE_DIR}/simbody_model.cpp)
set_property(SOURCE ${CMAKE_CURRENT_SOURCE_DIR}/simbody_model.cpp APPEND PROPERTY
             COMPILE_DEFINITIONS $<$<NOT:$<CONFIG:Debug>>:EIGEN_NO_DEBUG>)
dac_add_library(simbody
  SOURCES simbody_model.cpp simbody_plant.cpp
  DEPS Eigen3::Eigen dac::framework dac::multibody
  PRIVATE_DEPS ${Simbody_LIBRARIES})
target_include_directories(dac_simbody SYSTEM PRIVATE ${Simbody_INCLUDE_DIR})
