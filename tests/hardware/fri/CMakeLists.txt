dac_add_test(test_fri_packet SOURCES fri_packet_test.cpp LIBS dac::hardware)
dac_add_test(test_sequence_tracker SOURCES sequence_tracker_test.cpp LIBS dac::hardware)
dac_add_test(test_krc_link SOURCES krc_link_test.cpp LIBS dac::hardware)
dac_add_test(test_fri_client SOURCES fri_client_test.cpp LIBS dac::hardware)
dac_add_test(test_fri_pc_session SOURCES fri_pc_session_test.cpp LIBS dac::hardware)
# The emulator's and the robot's tests time real UDP exchanges on loopback: they run alone
# (SERIAL), as a loaded machine would make their PC late (both failed so, now and then, beside
# the browser and campaign tests).
dac_add_test(test_fri_robot SOURCES fri_robot_test.cpp
             LIBS dac::hardware dac::analysis dac::realtime SERIAL)
if(TARGET dac_krc_emulator)
  add_dependencies(test_fri_robot dac_krc_emulator)
endif()
dac_add_test(test_krc_emulator SOURCES krc_emulator_test.cpp LIBS dac::hardware SERIAL)
