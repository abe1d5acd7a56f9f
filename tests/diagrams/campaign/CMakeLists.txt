# dac::campaigns: the spec and its design (the campaigns themselves: tests/examples/campaign).
foreach(_t spec design)
  dac_add_test(test_campaign_${_t} SOURCES ${_t}_test.cpp LIBS dac::campaigns)
endforeach()
