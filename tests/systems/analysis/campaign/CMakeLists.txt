# dac::campaign_engine: the run result's codec, the local engine, the journal, the statistics.
foreach(_t run_result local_engine journal statistics)
  dac_add_test(test_campaign_${_t} SOURCES ${_t}_test.cpp LIBS dac::campaign_engine)
endforeach()
