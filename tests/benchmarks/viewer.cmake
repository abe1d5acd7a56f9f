# What the browser viewer costs the flagship: the LWR phantom simulation with and without a
# Visualizer, its ViewerFeed, a ViewerServer and one SSE client (the baseline in the same binary).
if(TARGET dac_viewer_server AND TARGET dac_diagrams)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(DAC_BENCH_HTTPLIB REQUIRED cpp-httplib)
  dac_add_benchmark(dac_bench_viewer SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/viewer_bench.cpp
                    LIBS dac::viewer_server dac::visualization dac::diagrams dac::analysis
                         cpp-httplib)
  target_compile_definitions(dac_bench_viewer PRIVATE ${DAC_BENCH_HTTPLIB_CFLAGS_OTHER})
endif()
