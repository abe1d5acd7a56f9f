# dac_bench_plant: the LWR MultibodyPlant under a 1 kHz zero-order-hold torque, per integrator.
dac_add_benchmark(dac_bench_plant SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/plant_bench.cpp
  LIBS dac::analysis dac::primitives dac::multibody)
target_compile_definitions(dac_bench_plant PRIVATE DAC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
