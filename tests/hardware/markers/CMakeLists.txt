dac_add_test(test_marker_packet SOURCES marker_packet_test.cpp LIBS dac::hardware)
dac_add_test(test_marker_key SOURCES marker_key_test.cpp LIBS dac::hardware ${DAC_SODIUM_LIBRARY})
dac_add_test(test_marker_receiver SOURCES marker_receiver_test.cpp
             LIBS dac::hardware dac::analysis dac::realtime)
if(TARGET dac_marker_sender)
  add_dependencies(test_marker_receiver dac_marker_sender)
endif()
dac_add_test(test_marker_positions SOURCES marker_positions_test.cpp LIBS dac::hardware)
dac_add_test(test_phantom_marker_motion SOURCES phantom_marker_motion_test.cpp LIBS dac::hardware)
# Its own binary: it replaces the global allocator to count allocations.
dac_add_test(test_marker_receiver_allocation SOURCES marker_receiver_allocation_test.cpp
             LIBS dac::hardware dac::realtime)
