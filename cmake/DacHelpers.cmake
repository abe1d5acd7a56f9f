# Helpers shared by every folder's CMakeLists.txt.

# Warnings for dac's own code (errors when DAC_WERROR is on).
function(dac_set_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
                                           -Wold-style-cast -Wcast-align -Woverloaded-virtual
                                           -Wno-restrict)  # GCC 12 false positives (bug 105329)
  if(DAC_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

# dac_add_library(<name> SOURCES ... [DEPS ...] [PRIVATE_DEPS ...])
# Creates the static library dac_<name>, alias dac::<name>, exported and part of dac::dac.
function(dac_add_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;PRIVATE_DEPS" ${ARGN})
  set(target dac_${name})
  add_library(${target} STATIC ${ARG_SOURCES})
  add_library(dac::${name} ALIAS ${target})
  target_include_directories(${target} PUBLIC $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>
                                              $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(${target} PUBLIC ${ARG_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${name})
  dac_set_warnings(${target})
  set_property(GLOBAL APPEND PROPERTY DAC_EXPORTED_TARGETS ${target})
  set_property(GLOBAL APPEND PROPERTY DAC_COMPONENTS ${target})
endfunction()

# Marks sources that include Simbody: C++17 and without NDEBUG (systems/README.md: Simbody 3.7 headers
# break under C++20, and Debian's Simbody is built without NDEBUG, which changes class layout).
# They also skip the tests' precompiled header, which is C++20 with NDEBUG.
function(dac_simbody_sources)
  set_source_files_properties(${ARGN} PROPERTIES COMPILE_OPTIONS "-std=c++17;-UNDEBUG"
                                                 SKIP_PRECOMPILE_HEADERS ON)
endfunction()

# Every executable loads SUNDIALS before Simbody (systems/README.md: libSimTKmath exports old copies of
# SUNDIALS' N_V* symbols, and the library loaded first wins). Listing SUNDIALS first in
# target_link_libraries is not enough: CMake orders the link line by dependency, so Simbody
# (needed by dac_multibody) lands before SUNDIALS (needed by dac_analysis). Release builds got
# away with it because --as-needed dropped the direct libSimTKmath entry; under the asan preset
# it stayed, and CVODE's N_VScale jumped into Simbody's copy (SEGV in the planar examples). So
# the SUNDIALS libraries are also named ahead of every object, kept by --no-as-needed.
function(dac_link_executable target)
  target_link_libraries(${target} PRIVATE ${DAC_SUNDIALS_TARGETS} ${ARGN})
  set(first)
  foreach(sundials ${DAC_SUNDIALS_TARGETS})
    list(APPEND first $<TARGET_LINKER_FILE:${sundials}_shared>)  # SUNDIALS::x wraps x_shared
  endforeach()
  target_link_options(${target} BEFORE PRIVATE "LINKER:--push-state,--no-as-needed" ${first}
                      "LINKER:--pop-state")
  dac_set_warnings(${target})
endfunction()

# The test code's own compile settings (tests/CMakeLists.txt): in optimised builds it is compiled
# at DAC_TEST_OPTIMIZATION, and every test binary reuses one precompiled header of gtest, gmock,
# rapidcheck and Eigen. The libraries under test keep the build type's flags (-O3 in Release).
# GCC 12 at -O1 warns "may be used uninitialized" inside Eigen's storage of matrices filled by
# the comma initializer, and array-bounds / stringop-overflow inside std::string's moves and
# copies: false positives of its -O1 flow analysis, known GCC 12 regressions (the asan preset
# meets the first too), off for the test code only.
set(DAC_TEST_GCC12_O1_FALSE_POSITIVES -Wno-maybe-uninitialized -Wno-array-bounds
                                      -Wno-stringop-overflow)
function(dac_test_compile_settings target)
  set(optimised $<CONFIG:Release,RelWithDebInfo,MinSizeRel>)
  target_compile_options(
    ${target} PRIVATE
    "$<${optimised}:${DAC_TEST_OPTIMIZATION};${DAC_TEST_GCC12_O1_FALSE_POSITIVES}>")
endfunction()

# dac_add_test(<name> SOURCES ... [LIBS ...] [LABELS ...] [TIMEOUT s] [SERIAL])
# A gtest + rapidcheck binary; each gtest case becomes a ctest test. SERIAL: its cases never run
# alongside other tests (real-time processes on loopback that a loaded machine would starve).
function(dac_add_test name)
  cmake_parse_arguments(ARG "SERIAL" "TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  dac_link_executable(${name} ${ARG_LIBS} GTest::gtest GTest::gmock GTest::gtest_main rapidcheck_gtest rapidcheck)
  dac_test_compile_settings(${name})
  target_precompile_headers(${name} REUSE_FROM dac_test_pch)
  target_compile_definitions(${name} PRIVATE DAC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             DAC_BINARY_DIR="${PROJECT_BINARY_DIR}")
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)  # "support/..."
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  set(_properties TIMEOUT ${ARG_TIMEOUT})
  if(ARG_LABELS)
    list(APPEND _properties LABELS "${ARG_LABELS}")
  endif()
  if(ARG_SERIAL)
    list(APPEND _properties RUN_SERIAL TRUE)
  endif()
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST PROPERTIES ${_properties})
endfunction()

# dac_add_benchmark(<name> SOURCES ... [LIBS ...]) — a Google Benchmark binary. Not part of
# `all`: the `benchmarks` target builds them (the build preset "release" builds both; the test
# workflow, which CI runs, builds `all` only and so stays within its time).
function(dac_add_benchmark name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} EXCLUDE_FROM_ALL ${ARG_SOURCES})
  add_dependencies(benchmarks ${name})
  dac_link_executable(${name} ${ARG_LIBS} benchmark::benchmark)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/benchmarks)
endfunction()

# dac_add_example(<name> SOURCES ... [LIBS ...]) — an installed executable.
# An example's own sources are its command line and set-up (CLI11, config files, printing); what
# it runs lives in the libraries, compiled at the build's level. Like the tests, they are compiled
# at DAC_EXAMPLE_OPTIMIZATION in optimised builds: CLI11's header-only templates take most of
# their compile time, a third less at -O1.
set(DAC_EXAMPLE_OPTIMIZATION "-O1" CACHE STRING
    "Optimisation flag of the examples' own sources (not their libraries) in optimised builds")
function(dac_add_example name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  dac_link_executable(${name} ${ARG_LIBS})
  target_compile_options(
    ${name} PRIVATE "$<$<CONFIG:Release,RelWithDebInfo,MinSizeRel>:${DAC_EXAMPLE_OPTIMIZATION}>")
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
  install(TARGETS ${name} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endfunction()

include(GoogleTest OPTIONAL)
