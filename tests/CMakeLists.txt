# The test code is compiled at this level in optimised builds (dac_test_compile_settings); the
# libraries it tests are not. Most of a test's compile time is gtest, rapidcheck and Eigen
# templates, and their speed in a test does not matter: -O1 builds them in about 2/3 of -O3's time.
set(DAC_TEST_OPTIMIZATION "-O1" CACHE STRING "Optimisation flag of the test code in optimised builds")

# The precompiled header every test binary reuses (dac_add_test): the headers all tests include.
# Its host is a test binary itself so that its flags (-fPIE, optimisation, warnings) are theirs.
add_executable(dac_test_pch support/test_pch_host.cpp)
dac_link_executable(dac_test_pch GTest::gtest GTest::gmock GTest::gtest_main rapidcheck_gtest rapidcheck
                    Eigen3::Eigen)
dac_test_compile_settings(dac_test_pch)
target_precompile_headers(dac_test_pch PRIVATE <cmath> <functional> <memory> <string> <vector>
                          <Eigen/Dense> <gmock/gmock.h> <gtest/gtest.h> <rapidcheck.h>
                          <rapidcheck/gtest.h>)

# Tests mirror the source tree; each folder with a CMakeLists.txt is added.
foreach(dir systems/framework systems/analysis systems/primitives systems/constraints
            systems/multibody systems/control systems/visualization diagrams hardware examples
            install)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
if(DAC_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
