# dac_control micro-benchmarks: the eq. (20) hierarchy on a 7-DOF arm against a hand-written
# single-task operational-space controller and the tests' single-task reference (the baselines in
# the same binary), and the whole 1 kHz control tick through HandsOnController (robot model,
# metaball field, the controller's blocks) against the same tick written on the laws and the
# robot model's dynamics call alone.
dac_add_benchmark(dac_bench_control
                  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/control_bench.cpp
                          ${PROJECT_SOURCE_DIR}/tests/systems/control/operational_space_reference.cpp
                  LIBS dac::control dac::constraint_blocks dac::multibody)
target_compile_definitions(dac_bench_control PRIVATE DAC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# "systems/control/operational_space_reference.h"
target_include_directories(dac_bench_control PRIVATE ${PROJECT_SOURCE_DIR}/tests)
