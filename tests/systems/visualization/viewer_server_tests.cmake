# The web half of the viewer (included by this folder's CMakeLists.txt): ViewerServer over real
# sockets, ReplayRecorder, and both in headless Chromium (label "browser"). The browser tests are
# only registered when CMake finds chromium (they are never skipped: without it they do not exist,
# and a warning says so).
find_package(PkgConfig REQUIRED)
pkg_check_modules(DAC_TEST_HTTPLIB REQUIRED cpp-httplib)
find_package(nlohmann_json REQUIRED)
find_program(DAC_CHROMIUM NAMES chromium chromium-browser)
set(_viewer_test_targets)
foreach(name viewer_server replay_recorder)
  dac_add_test(test_${name} SOURCES ${name}_test.cpp
               LIBS dac::viewer_server cpp-httplib nlohmann_json::nlohmann_json
               LABELS visualization)
  list(APPEND _viewer_test_targets test_${name})
  # The served three.js is compared with libjs-three's own files.
  target_compile_definitions(test_${name} PRIVATE DAC_THREE_JS_DIR="${DAC_THREE_JS_DIR}")
  if(DAC_CHROMIUM)
    dac_add_test(test_${name}_browser SOURCES ${name}_browser_test.cpp
                 LIBS dac::viewer_server cpp-httplib nlohmann_json::nlohmann_json
                 LABELS browser TIMEOUT 120)
    target_compile_definitions(test_${name}_browser PRIVATE DAC_CHROMIUM="${DAC_CHROMIUM}")
    list(APPEND _viewer_test_targets test_${name}_browser)
  endif()
endforeach()
if(NOT DAC_CHROMIUM)
  message(WARNING "chromium not found: the viewer's browser tests (test_viewer_server_browser, "
                  "test_replay_recorder_browser, test_example_viewer) are not built; "
                  "cmake/install-deps.sh installs it")
endif()
foreach(target ${_viewer_test_targets})
  target_compile_definitions(${target} PRIVATE ${DAC_TEST_HTTPLIB_CFLAGS_OTHER})
endforeach()
