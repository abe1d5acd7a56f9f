# cmake -P script: configure, build and run the downstream project against the package installed
# in PREFIX (install.Prefix); fail on any error.
#   -DPREFIX -DSOURCE_DIR -DWORK_DIR -DGENERATOR -DCXX_FLAGS -DLINKER_FLAGS
cmake_minimum_required(VERSION 3.25)  # the policies of a script run with -P
file(REMOVE_RECURSE ${WORK_DIR})
function(step)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE result OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT result EQUAL 0)
    message(FATAL_ERROR "step failed (${result}): ${ARGN}\n${out}\n${err}")
  endif()
  set(step_output "${out}" PARENT_SCOPE)
endfunction()
step(${CMAKE_COMMAND} -S ${SOURCE_DIR} -B ${WORK_DIR}/build -G ${GENERATOR}
     -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH=${PREFIX}
     "-DCMAKE_CXX_FLAGS=${CXX_FLAGS}" "-DCMAKE_EXE_LINKER_FLAGS=${LINKER_FLAGS}")
step(${CMAKE_COMMAND} --build ${WORK_DIR}/build)
step(${WORK_DIR}/build/downstream_app)
if(NOT step_output MATCHES "x\\(1\\) = 0\\.3678")
  message(FATAL_ERROR "downstream_app printed an unexpected result:\n${step_output}")
endif()
message(STATUS "downstream_app: ${step_output}")
