# Installs dac into a scratch prefix and builds a tiny downstream project against it with
# find_package(dac) and target_link_libraries(app dac::dac). It gets this build's global compiler
# and linker flags: a program linking the asan preset's instrumented libraries needs the
# sanitizer runtime too.
add_test(NAME install.DownstreamProjectBuildsAndRuns
         COMMAND ${CMAKE_COMMAND}
                 -DBUILD_DIR=${PROJECT_BINARY_DIR}
                 -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/downstream
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/downstream_work
                 "-DCXX_FLAGS=${CMAKE_CXX_FLAGS}" "-DLINKER_FLAGS=${CMAKE_EXE_LINKER_FLAGS}"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/run_downstream.cmake)
set_tests_properties(install.DownstreamProjectBuildsAndRuns PROPERTIES TIMEOUT 600 LABELS install)
