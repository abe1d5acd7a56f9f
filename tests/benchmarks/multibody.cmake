# dac_bench_multibody: RobotModel against Simbody straight, dac::simbody's SimbodyModel and
# orocos-kdl (benchmarks only).
if(NOT DAC_WITH_SIMBODY)
  return()
endif()
find_package(orocos_kdl REQUIRED)
dac_simbody_sources(${CMAKE_CURRENT_SOURCE_DIR}/multibody_bench.cpp)
dac_add_benchmark(dac_bench_multibody SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/multibody_bench.cpp
  LIBS dac::multibody dac::simbody ${Simbody_LIBRARIES} ${urdfdom_LIBRARIES} ${orocos_kdl_LIBRARIES})
target_include_directories(dac_bench_multibody SYSTEM PRIVATE
  ${Simbody_INCLUDE_DIR} ${urdfdom_INCLUDE_DIRS} ${orocos_kdl_INCLUDE_DIRS})
target_compile_definitions(dac_bench_multibody PRIVATE DAC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
