# dac_bench_campaign: a campaign run against the same simulation in a hand-written loop, and the
# local engine's 2-worker throughput against 1. campaign_mpi.sh times mpirun -n 2 against it.
if(NOT TARGET dac_campaigns)
  return()
endif()
dac_add_benchmark(dac_bench_campaign SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/campaign_bench.cpp
  LIBS dac::campaigns)
