# dac_bench_simbody_plant: one derivative evaluation of the LWR, MultibodyPlant against SimbodyPlant.
if(NOT DAC_WITH_SIMBODY)
  return()
endif()
dac_add_benchmark(dac_bench_simbody_plant SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/simbody_plant_bench.cpp
  LIBS dac::multibody dac::simbody)
target_compile_definitions(dac_bench_simbody_plant PRIVATE DAC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
