# libFuzzer targets for the FRI decoders and the marker stream decoder (versions 1 and 2): a small
# CMake project of its own, because the fuzzers need clang++ (-fsanitize=fuzzer) while dac builds
# with g++ by default. Driven from ctest by run_fuzzers.cmake (test fuzz.fri_decoders); by hand:
#   cmake -S tests/fuzz -B build/fuzz -G Ninja -DCMAKE_CXX_COMPILER=clang++
#   cmake --build build/fuzz -j2
#   build/fuzz/fuzz_fri_measurement -runs=1000000 build/fuzz/work tests/fuzz/corpus/measurement
#   build/fuzz/fuzz_marker_packet -runs=1000000 build/fuzz/work-m tests/fuzz/corpus/markers
cmake_minimum_required(VERSION 3.25)
project(dac_fuzz LANGUAGES CXX)

if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "tests/fuzz needs clang++ for libFuzzer (got ${CMAKE_CXX_COMPILER_ID}); "
                      "configure with -DCMAKE_CXX_COMPILER=clang++")
endif()
if(NOT DAC_SOURCE_DIR)
  get_filename_component(DAC_SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/../.. ABSOLUTE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

# Headers are included as "dac/hardware/...", through the main build's include layout.
include(${DAC_SOURCE_DIR}/cmake/DacLayout.cmake)
dac_create_include_tree(${CMAKE_BINARY_DIR}/include ${DAC_SOURCE_DIR})

set(_san -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
set(_warn -Wall -Wextra -Wpedantic -Werror)

add_library(dac_fri_codec_fuzz STATIC ${DAC_SOURCE_DIR}/hardware/fri/fri_packet.cpp)
target_include_directories(dac_fri_codec_fuzz PUBLIC ${CMAKE_BINARY_DIR}/include)
target_compile_options(dac_fri_codec_fuzz PUBLIC ${_san} PRIVATE -fsanitize=fuzzer-no-link ${_warn})
target_link_options(dac_fri_codec_fuzz PUBLIC ${_san})

foreach(kind measurement command)
  add_executable(fuzz_fri_${kind} fri_${kind}_fuzz.cpp)
  target_compile_options(fuzz_fri_${kind} PRIVATE -fsanitize=fuzzer ${_warn})
  target_link_options(fuzz_fri_${kind} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(fuzz_fri_${kind} PRIVATE dac_fri_codec_fuzz)
endforeach()

# The marker stream decoder (hardware/markers/marker_packet.h), versions 1 and 2 (the MAC:
# marker_key.cpp, libsodium).
find_library(DAC_SODIUM_LIBRARY NAMES sodium REQUIRED)
add_library(dac_marker_codec_fuzz STATIC ${DAC_SOURCE_DIR}/hardware/markers/marker_packet.cpp
                                         ${DAC_SOURCE_DIR}/hardware/markers/marker_key.cpp)
target_include_directories(dac_marker_codec_fuzz PUBLIC ${CMAKE_BINARY_DIR}/include)
target_link_libraries(dac_marker_codec_fuzz PUBLIC ${DAC_SODIUM_LIBRARY})
target_compile_options(dac_marker_codec_fuzz PUBLIC ${_san} PRIVATE -fsanitize=fuzzer-no-link ${_warn})
target_link_options(dac_marker_codec_fuzz PUBLIC ${_san})
add_executable(fuzz_marker_packet marker_packet_fuzz.cpp)
target_compile_options(fuzz_marker_packet PRIVATE -fsanitize=fuzzer ${_warn})
target_link_options(fuzz_marker_packet PRIVATE -fsanitize=fuzzer)
target_link_libraries(fuzz_marker_packet PRIVATE dac_marker_codec_fuzz)

# Writes the seed corpus (committed under corpus/); run_fuzzers.cmake checks it has not drifted.
add_executable(make_fri_seed_corpus make_seed_corpus.cpp ${DAC_SOURCE_DIR}/hardware/fri/fri_packet.cpp
                                    ${DAC_SOURCE_DIR}/hardware/markers/marker_packet.cpp
                                    ${DAC_SOURCE_DIR}/hardware/markers/marker_key.cpp)
target_include_directories(make_fri_seed_corpus PRIVATE ${CMAKE_BINARY_DIR}/include)
target_link_libraries(make_fri_seed_corpus PRIVATE ${DAC_SODIUM_LIBRARY})
target_compile_options(make_fri_seed_corpus PRIVATE ${_warn})
