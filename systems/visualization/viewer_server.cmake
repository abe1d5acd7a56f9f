# dac_viewer_server — the web half of the viewer (included by this folder's CMakeLists.txt):
# ViewerServer (cpp-httplib, server-sent events), ReplayRecorder (one self-contained HTML file)
# and the page itself (web/viewer.html, web/viewer.js, built into the library as text), with
# three.js r111 from Debian's libjs-three.

# Where three.min.js and examples/js/controls/OrbitControls.js are (never a CDN).
set(DAC_THREE_JS_DIR "/usr/share/javascript/three" CACHE PATH
    "Folder of three.js r111 (three.min.js, examples/js/controls/OrbitControls.js): libjs-three")
foreach(_file three.min.js examples/js/controls/OrbitControls.js)
  if(NOT EXISTS "${DAC_THREE_JS_DIR}/${_file}")
    message(FATAL_ERROR "viewer: ${DAC_THREE_JS_DIR}/${_file} not found: install libjs-three "
                        "(cmake/install-deps.sh) or set DAC_THREE_JS_DIR")
  endif()
endforeach()

# Debian's cpp-httplib is a compiled library; its header must see the library's own options.
find_package(PkgConfig REQUIRED)
pkg_check_modules(DAC_HTTPLIB REQUIRED cpp-httplib>=0.11)
find_package(nlohmann_json REQUIRED)
find_package(Threads REQUIRED)

# The page files as C++ text (regenerated when they change): web/ and three.js (internal/web_assets.h).
set(_web ${CMAKE_CURRENT_SOURCE_DIR}/web)
set(_assets ${CMAKE_CURRENT_BINARY_DIR}/viewer_web_assets.cpp)
set(_three ${DAC_THREE_JS_DIR}/three.min.js)
set(_orbit ${DAC_THREE_JS_DIR}/examples/js/controls/OrbitControls.js)
add_custom_command(
  OUTPUT ${_assets}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${_assets} -DNAMESPACE=dac::visualization::internal
          -DFUNCTION=WebAssets -DHEADER=dac/systems/visualization/internal/web_assets.h
          "-DINPUTS=viewer.html=${_web}/viewer.html|viewer.js=${_web}/viewer.js|three.min.js=${_three}|OrbitControls.js=${_orbit}"
          -P ${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake
  DEPENDS ${_web}/viewer.html ${_web}/viewer.js ${_three} ${_orbit}
          ${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake
  COMMENT "Embedding the viewer page (web/viewer.html, web/viewer.js, three.js)"
  VERBATIM)

dac_add_library(viewer_server
  SOURCES viewer_page.cpp viewer_server.cpp replay_recorder.cpp ${_assets}
  DEPS Threads::Threads dac::replay_codec
  PRIVATE_DEPS cpp-httplib $<BUILD_INTERFACE:nlohmann_json::nlohmann_json> ${DAC_SODIUM_LIBRARY})
target_compile_definitions(dac_viewer_server PRIVATE ${DAC_HTTPLIB_CFLAGS_OTHER})
