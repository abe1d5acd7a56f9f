# The marker stream's decode on a 2-marker frame: version 1 (no tag, the baseline) against
# version 2 (the crypto_auth tag verified, then the same decode), and the sender's signing.
dac_add_benchmark(dac_bench_markers SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/markers_bench.cpp
                  LIBS dac::hardware dac::realtime)
