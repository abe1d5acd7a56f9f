if(NOT TARGET dac_visualization)
  return()
endif()
# The Visualizer's cost in the real-time tick: a 1 kHz LWR control diagram (RobotDynamicsEvaluator,
# MetaballField, HandsOnController, a hold on the torque) under the RealtimeExecutor with and
# without the Visualizer (the baseline in the same binary), the publish alone with its per-publish
# p99 (manual time), and the feed's surface extraction.
dac_add_benchmark(dac_bench_visualization
                  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/visualization_bench.cpp
                  LIBS dac::visualization dac::realtime dac::control dac::constraint_blocks
                       dac::multibody dac::primitives)
target_compile_definitions(dac_bench_visualization PRIVATE DAC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_include_directories(dac_bench_visualization PRIVATE ${PROJECT_SOURCE_DIR}/tests)
