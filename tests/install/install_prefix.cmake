# cmake -P script: installs the component "development" of BUILD_DIR into PREFIX, emptied first
# (a header the install no longer puts there must not linger).   -DBUILD_DIR -DPREFIX
cmake_minimum_required(VERSION 3.25)  # the policies of a script run with -P
file(REMOVE_RECURSE ${PREFIX})
execute_process(COMMAND ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${PREFIX}
                        --component development
                RESULT_VARIABLE result OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT result EQUAL 0)
  message(FATAL_ERROR "cmake --install ${BUILD_DIR} --prefix ${PREFIX} failed (${result}):\n"
                      "${out}\n${err}")
endif()
