dac_add_test(test_realtime_executor SOURCES realtime_executor_test.cpp
             LIBS dac::realtime dac::primitives)
# Counts heap allocations (replaces operator new and, outside ASan, malloc): a binary of its own.
dac_add_test(test_realtime_executor_allocation SOURCES realtime_executor_allocation_test.cpp
             LIBS dac::realtime dac::primitives)
dac_add_test(test_log_ring SOURCES log_ring_test.cpp LIBS dac::realtime)
dac_add_test(test_csv_log_writer SOURCES csv_log_writer_test.cpp LIBS dac::realtime)
# 60 s of real time at 1 kHz: label "long" (ctest -LE long skips it).
dac_add_test(test_csv_log_writer_long SOURCES csv_log_writer_long_test.cpp
             LIBS dac::realtime dac::primitives LABELS long TIMEOUT 240)
# The executor paced by FriRobot against the emulated KRC over loopback UDP (needs dac_hardware).
if(TARGET dac_hardware)
  dac_add_test(test_realtime_executor_fri SOURCES realtime_executor_fri_test.cpp
               LIBS dac::analysis dac::realtime dac::hardware)
  target_include_directories(test_realtime_executor_fri PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../fri)
endif()
# The Simulator and the executor give the same event semantics (random diagrams, rapidcheck).
dac_add_test(test_event_semantics_equivalence SOURCES event_semantics_equivalence_test.cpp
             LIBS dac::analysis dac::realtime dac::primitives)
