# The scenario builders with each robot that fits them (RobotChoice): short runs, the FRI ones
# against an emulated KRC on loopback UDP.
dac_add_test(test_robot_choice SOURCES robot_choice_test.cpp
             LIBS dac::diagrams dac::analysis dac::hardware)
# The planar family's one builder: what the surface option changes and what it shares.
dac_add_test(test_planar_scenario SOURCES planar_scenario_test.cpp LIBS dac::diagrams)
# The latency-compensated field in the LWR phantom scenario (short runs, the true surface).
dac_add_test(test_surface_compensation SOURCES surface_compensation_test.cpp
             LIBS dac::diagrams dac::analysis dac::realtime)
target_compile_definitions(test_surface_compensation PRIVATE DAC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_subdirectory(experiments)
add_subdirectory(campaign)
# The package's embedded data files (package_data.h).
dac_add_test(test_package_data SOURCES package_data_test.cpp LIBS dac::diagrams)
# The Python module dac (diagrams/python), when it is built.
add_subdirectory(python)
