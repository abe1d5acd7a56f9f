# dac::simbody: the Simbody tree against RobotModel, the SimbodyPlant against MultibodyPlant (and
# the link-order guard: these binaries link SUNDIALS and Simbody), and the flagship scenario with
# the Simbody plant as the robot.
dac_add_test(test_simbody_model SOURCES simbody_model_test.cpp LIBS dac::simbody dac::multibody)
dac_add_test(test_simbody_plant SOURCES simbody_plant_test.cpp
             LIBS dac::analysis dac::primitives dac::simbody dac::multibody)
if(TARGET dac_experiments)
  dac_add_test(test_simbody_plant_flagship SOURCES simbody_plant_flagship_test.cpp
               LIBS dac::experiments dac::diagrams dac::simbody)
endif()
