# Finds dac's dependencies (all from Debian 12; see cmake/install-deps.sh).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(SUNDIALS 6.4 REQUIRED)
# Simbody is needed by dac::simbody only (the Simbody plant, and the reference the multibody tests
# compare with); the core libraries build without it.
option(DAC_WITH_SIMBODY "Build dac::simbody (the Simbody plant) and the tests that compare with it" ON)
if(DAC_WITH_SIMBODY)
  find_package(Simbody REQUIRED)
endif()
find_package(urdfdom REQUIRED)
find_package(Threads REQUIRED)
# libsodium (Debian libsodium-dev): the marker stream's message authentication code
# (hardware/markers/marker_key.h, crypto_auth). Linked by name, so the installed package needs no
# CMake module for it (libsodium ships none).
find_library(DAC_SODIUM_LIBRARY NAMES sodium REQUIRED)
find_path(DAC_SODIUM_INCLUDE_DIR sodium.h REQUIRED)

set(DAC_SUNDIALS_TARGETS
    SUNDIALS::cvode SUNDIALS::arkode SUNDIALS::nvecserial SUNDIALS::sunmatrixdense
    SUNDIALS::sunlinsoldense SUNDIALS::sunnonlinsolnewton SUNDIALS::sunnonlinsolfixedpoint)

if(DAC_BUILD_TESTS OR DAC_BUILD_BENCHMARKS)
  find_package(GTest REQUIRED)
  find_package(rapidcheck REQUIRED)
endif()
if(DAC_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()
