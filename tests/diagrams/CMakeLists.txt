# The scenario builders with each robot that fits them (RobotChoice): short runs, the FRI ones
# against an emulated KRC on loopback UDP.
dac_add_test(test_robot_choice SOURCES robot_choice_test.cpp
             LIBS dac::diagrams dac::analysis dac::hardware)
