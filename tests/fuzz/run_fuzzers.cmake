# ctest driver for the FRI and marker-stream fuzzers (test fuzz.fri_decoders, see
# tests/hardware/CMakeLists.txt):
# configure + build tests/fuzz with clang++, check the committed seed corpus is what
# make_fri_seed_corpus writes, then run each libFuzzer target on it for a bounded number of runs
# and time. Any crash, sanitizer report or property violation fails the test. Without clang++ it
# prints DAC_FUZZ_SKIPPED, which the test property turns into "skipped" (not run).
#   -DSOURCE_DIR -DBINARY_DIR -DCLANGXX -DRUNS -DSECONDS -DGENERATOR
if(NOT CLANGXX OR NOT EXISTS "${CLANGXX}")
  message("DAC_FUZZ_SKIPPED: clang++ not found; the FRI decoder fuzzers were NOT run")
  return()
endif()

set(fuzz_src ${SOURCE_DIR}/tests/fuzz)
execute_process(
  COMMAND ${CMAKE_COMMAND} -S ${fuzz_src} -B ${BINARY_DIR} -G ${GENERATOR}
          -DCMAKE_CXX_COMPILER=${CLANGXX} -DCMAKE_BUILD_TYPE=RelWithDebInfo
          -DDAC_SOURCE_DIR=${SOURCE_DIR}
  RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "configuring tests/fuzz with ${CLANGXX} failed (${rc})")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} --build ${BINARY_DIR} --parallel 2 RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "building tests/fuzz failed (${rc})")
endif()

# The committed seed corpus must be the generator's output.
file(REMOVE_RECURSE ${BINARY_DIR}/seed-check)
execute_process(COMMAND ${BINARY_DIR}/make_fri_seed_corpus ${BINARY_DIR}/seed-check RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "make_fri_seed_corpus failed (${rc})")
endif()
foreach(kind measurement command markers)
  file(GLOB generated RELATIVE ${BINARY_DIR}/seed-check/${kind} ${BINARY_DIR}/seed-check/${kind}/*)
  file(GLOB committed RELATIVE ${fuzz_src}/corpus/${kind} ${fuzz_src}/corpus/${kind}/*)
  list(SORT generated)
  list(SORT committed)
  if(NOT generated STREQUAL committed)
    message(FATAL_ERROR "tests/fuzz/corpus/${kind} holds [${committed}], the generator writes "
                        "[${generated}]: regenerate with make_fri_seed_corpus tests/fuzz/corpus")
  endif()
  foreach(f ${generated})
    file(SHA256 ${BINARY_DIR}/seed-check/${kind}/${f} a)
    file(SHA256 ${fuzz_src}/corpus/${kind}/${f} b)
    if(NOT a STREQUAL b)
      message(FATAL_ERROR "tests/fuzz/corpus/${kind}/${f} differs from the generator's output")
    endif()
  endforeach()
endforeach()

# corpus folder → fuzzer executable
set(fuzzer_measurement fuzz_fri_measurement)
set(fuzzer_command fuzz_fri_command)
set(fuzzer_markers fuzz_marker_packet)
set(max_len_measurement 2048)
set(max_len_command 2048)
set(max_len_markers 4096)  # the largest marker datagram is 3160 bytes (version 2, 256 markers)
foreach(kind measurement command markers)
  set(exe ${fuzzer_${kind}})
  set(work ${BINARY_DIR}/work/${kind})
  file(REMOVE_RECURSE ${work})
  file(MAKE_DIRECTORY ${work} ${BINARY_DIR}/artifacts)
  # New inputs go to the work dir (first); the committed corpus (second) is only read.
  execute_process(
    COMMAND ${BINARY_DIR}/${exe} -runs=${RUNS} -max_total_time=${SECONDS} -max_len=${max_len_${kind}}
            -artifact_prefix=${BINARY_DIR}/artifacts/${kind}- -print_final_stats=1
            ${work} ${fuzz_src}/corpus/${kind}
    RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  string(REGEX MATCH "Done [0-9]+ runs in [0-9]+ second" done "${err}")
  string(REGEX MATCH "stat::number_of_executed_units: *[0-9]+" units "${err}")
  message("${exe}: exit ${rc}; ${done}; ${units}")
  if(NOT rc EQUAL 0)
    message("${err}")
    message(FATAL_ERROR "${exe} failed; crashing input under ${BINARY_DIR}/artifacts")
  endif()
endforeach()
