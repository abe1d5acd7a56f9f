# The latency compensation's cost in the real-time tick: the LWR's 1 kHz hands-on control diagram
# over a tracked 1000-point patch (40 Hz frames) under the RealtimeExecutor, the field fed by the
# frames as they come (eq. 17, the baseline in the same binary) or through the predictor and the
# margin (diagrams/surface_compensation.h).
dac_add_benchmark(dac_bench_compensation
                  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/compensation_bench.cpp
                  LIBS dac::diagrams dac::realtime dac::control dac::constraint_blocks
                       dac::multibody dac::primitives)
target_compile_definitions(dac_bench_compensation PRIVATE DAC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_include_directories(dac_bench_compensation PRIVATE ${PROJECT_SOURCE_DIR}/tests)
