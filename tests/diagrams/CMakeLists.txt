# The scenario builders with each robot that fits them (RobotChoice): short runs, the FRI ones
# against an emulated KRC on loopback UDP.
dac_add_test(test_robot_choice SOURCES robot_choice_test.cpp
             LIBS dac::diagrams dac::analysis dac::hardware)
# The planar family's one builder: what the surface option changes and what it shares.
dac_add_test(test_planar_scenario SOURCES planar_scenario_test.cpp LIBS dac::diagrams)
