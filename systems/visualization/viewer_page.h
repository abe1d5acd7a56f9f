#pragma once
/// The viewer page's files, shared by the live server (ViewerServer) and the replay file
/// (ReplayRecorder): web/viewer.html and web/viewer.js, and three.js r111 with its OrbitControls
/// from Debian's libjs-three, all four built into the library (nothing is read at run time).

#include <string>
#include <string_view>

namespace dac::visualization {

/// web/viewer.html and web/viewer.js as built into the library.
std::string_view ViewerHtml();
std::string_view ViewerJs();

/// three.min.js and examples/js/controls/OrbitControls.js of libjs-three, as built into the
/// library (the folder CMake found at configure time: DAC_THREE_JS_DIR).
std::string_view ThreeJs();
std::string_view OrbitControlsJs();

/// The page for a live server: viewer.html loading /three.min.js, /OrbitControls.js and
/// /viewer.js, which reads /events.
std::string LivePage();

/// One self-contained page: viewer.html with the replay's header (JSON with no '<'), its payload
/// (base64), three.js, OrbitControls and viewer.js inlined; it plays the run back with no server
/// (ReplayRecorder writes both).
std::string ReplayPage(std::string_view title, std::string_view header_json,
                       std::string_view payload_base64);

/// `text` made safe inside a <script> element: "</script" and "<!--" cannot end or open a
/// comment in it (for JavaScript source: "<\/script", "<\!--").
std::string EscapeScriptText(std::string_view text);

}  // namespace dac::visualization
