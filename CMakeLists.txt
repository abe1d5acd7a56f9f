cmake_minimum_required(VERSION 3.25)
project(dac VERSION 0.1.0 DESCRIPTION "Dynamic Active Constraints: Drake-style systems for hands-on robotic surgery" LANGUAGES C CXX)

option(DAC_BUILD_TESTS "Build the tests" ON)
option(DAC_BUILD_BENCHMARKS "Build the benchmarks (tests/benchmarks)" ON)
option(DAC_BUILD_EXAMPLES "Build the examples" ON)
option(DAC_WITH_PYTHON "Build the Python module dac (diagrams/python; needs pybind11)" ON)
option(DAC_WERROR "Treat warnings in dac's own code as errors" ON)
# The browser viewer (systems/visualization: dac::visualization, dac::viewer_server with
# cpp-httplib and libjs-three's three.js): an optional component. dac::diagrams never links
# it; dac::experiments and the examples use it when it is built (the replay page, --viewer).
option(DAC_WITH_VIEWER "Build the browser viewer (cpp-httplib, libjs-three)" ON)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(GNUInstallDirs)
include(DacDependencies)
include(DacHelpers)
include(DacLayout)

# Headers are included as <dac/systems/...>, <dac/diagrams/...>, <dac/hardware/...>: the build
# tree's include/dac links those three folders only (cmake/DacLayout.cmake), and the install puts
# their public headers under include/dac.
dac_create_include_tree(${PROJECT_BINARY_DIR}/include ${PROJECT_SOURCE_DIR})

if(DAC_BUILD_TESTS)
  enable_testing()
endif()
# The Google Benchmark binaries (tests/benchmarks) are not part of `all`; this target builds them
# (empty without DAC_BUILD_BENCHMARKS).
add_custom_target(benchmarks)

add_subdirectory(systems)
foreach(dir diagrams hardware)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()

# dac::dac — everything. SUNDIALS comes first on purpose: Simbody's libSimTKmath exports its own
# old copies of SUNDIALS' N_V* symbols, and the library loaded first wins (systems/README.md).
get_property(DAC_COMPONENTS GLOBAL PROPERTY DAC_COMPONENTS)
add_library(dac INTERFACE)
add_library(dac::dac ALIAS dac)
target_link_libraries(dac INTERFACE ${DAC_SUNDIALS_TARGETS} ${DAC_COMPONENTS})
target_compile_features(dac INTERFACE cxx_std_20)  # the headers are C++20
set_property(GLOBAL APPEND PROPERTY DAC_EXPORTED_TARGETS dac)

if(DAC_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(DAC_BUILD_TESTS)
  add_subdirectory(tests)
endif()

include(DacInstall)
