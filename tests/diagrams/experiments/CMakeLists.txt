# dac::experiments: config files, the run log, the summary, the recorder block and the plant
# choice (short runs of the first engage).
foreach(_t config_io run_log run_summary run_recorder output_files)
  dac_add_test(test_${_t} SOURCES ${_t}_test.cpp LIBS dac::experiments)
endforeach()
if(TARGET dac_simbody)
  dac_add_test(test_plant_choice SOURCES plant_choice_test.cpp LIBS dac::experiments)
endif()
