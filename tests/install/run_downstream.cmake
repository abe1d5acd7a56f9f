# cmake -P script: configure, build and run the downstream project against the package installed
# in PREFIX (install.Prefix); fail on any error.
#   -DPREFIX -DSOURCE_DIR -DWORK_DIR -DGENERATOR -DCXX_FLAGS -DLINKER_FLAGS
#   -DPROJECT_DIR (the repository) -DSTRACE (strace: the files the experiment program opens)
#   -DTHREE_JS_DIR (the configure-time three.js folder, which the program must not read either)
cmake_minimum_required(VERSION 3.25)  # the policies of a script run with -P
file(REMOVE_RECURSE ${WORK_DIR})
file(MAKE_DIRECTORY ${WORK_DIR})
function(step)
  execute_process(COMMAND ${ARGN} WORKING_DIRECTORY ${WORK_DIR} RESULT_VARIABLE result
                  OUTPUT_VARIABLE out ERROR_VARIABLE err)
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

# The experiments from the installed package alone: every file the program (and what it starts:
# python3 for the plots, dot for the picture) opens or executes is outside the repository, whose
# tree holds the build and the install prefix too; so the prefix and this work folder are
# allowed, nothing else under PROJECT_DIR.
set(_out ${WORK_DIR}/experiment_out)
set(_trace ${WORK_DIR}/experiment.strace)
step(${CMAKE_COMMAND} -E env PWD=${WORK_DIR} ${STRACE} -f -qq -s 4096 -e trace=open,openat,execve,stat,newfstatat,access -o ${_trace}
     ${WORK_DIR}/build/downstream_experiment ${_out})
message(STATUS "downstream_experiment: ${step_output}")
set(_written planar_known.csv planar_known.summary.json planar_known_level_set.png
             planar_known_diagram.png)
if(WITH_VIEWER)
  list(APPEND _written planar_known.html)  # the replay page: only a build with the viewer
endif()
foreach(_file ${_written})
  if(NOT EXISTS ${_out}/${_file})
    message(FATAL_ERROR "downstream_experiment did not write ${_out}/${_file}")
  endif()
endforeach()
file(STRINGS ${_trace} _lines REGEX "\"${PROJECT_DIR}/")
set(_outside)
foreach(_line ${_lines})
  string(REGEX MATCH "\"(${PROJECT_DIR}/[^\"]*)\"" _match "${_line}")
  set(_path ${CMAKE_MATCH_1})
  string(FIND "${_path}" "${PREFIX}/" _in_prefix)
  string(FIND "${_path}" "${WORK_DIR}/" _in_work)
  if(NOT _in_prefix EQUAL 0 AND NOT _in_work EQUAL 0 AND NOT _path STREQUAL "${WORK_DIR}")
    list(APPEND _outside "${_line}")
  endif()
endforeach()
# Nor a folder fixed at configure time (three.js of libjs-three: the page embeds it).
file(STRINGS ${_trace} _configured REGEX "\"${THREE_JS_DIR}/")
list(APPEND _outside ${_configured})
if(_outside)
  list(JOIN _outside "\n" _outside)
  message(FATAL_ERROR "downstream_experiment reached into the repository (${PROJECT_DIR}) or "
                      "the configure-time ${THREE_JS_DIR}:\n"
                      "${_outside}")
endif()
