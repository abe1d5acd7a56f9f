#pragma once
/// The viewer's page files built into dac::viewer_server (viewer_server.cmake): "viewer.html",
/// "viewer.js" (web/), "three.min.js" and "OrbitControls.js" (three.js r111 of Debian's
/// libjs-three, copied at build time: nothing is read from its folder at run time).

#include <span>

#include "dac/systems/framework/embedded_file.h"

namespace dac::visualization::internal {

std::span<const systems::EmbeddedFile> WebAssets();

}  // namespace dac::visualization::internal
