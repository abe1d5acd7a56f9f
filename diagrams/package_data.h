#pragma once
/// The data files that ship inside the library, named by package URIs, so that a scenario's
/// defaults run wherever the library is installed (nothing is read from the source tree):
///
///   package://dac/models/lwr4plus.urdf     the KUKA LWR 4+ (systems/multibody/models)
///   package://dac/models/planar2.urdf      the planar 2-link arm
///   package://dac/models/planar3.urdf      the planar 3-link arm of §IV.A
///   package://dac/data/wave_template.xyz   the planar known-motion surface template (§IV.A)
///
/// Every config key that names a data file (arm.urdf, template_file) takes a file path or one of
/// these URIs; ReadDataFile and the loaders below accept both. The bytes are the files of the
/// source tree at build time (cmake/embed_files.cmake).

#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "dac/systems/constraints/point_cloud.h"
#include "dac/systems/framework/embedded_file.h"
#include "dac/systems/multibody/robot_model.h"

namespace dac::diagrams {

/// An embedded file: its path under package://dac/ (e.g. "models/lwr4plus.urdf") and its bytes.
using systems::EmbeddedFile;

/// "package://dac/".
inline constexpr std::string_view kPackagePrefix = "package://dac/";

/// True for a name starting with package://dac/ (a file of this package, not a path).
bool IsPackageUri(std::string_view name);

/// Every embedded file's URI, e.g. "package://dac/models/lwr4plus.urdf".
std::vector<std::string> PackageUris();

/// The bytes of a package URI; throws std::invalid_argument naming it and listing the known
/// URIs when there is no such file.
std::string_view PackageFile(std::string_view uri);

/// The text of `name`: a package URI's bytes, or the file's contents; throws
/// std::invalid_argument naming `name` when it does not exist or cannot be read.
std::string ReadDataFile(const std::string& name);

/// The robot model of a URDF file or package URI (errors name `urdf`).
multibody::RobotModel LoadRobotModel(const std::string& urdf,
                                     const multibody::RobotModelOptions& options = {});

/// A point cloud from a file (constraints::LoadPointCloud, by extension) or a package URI
/// (.xyz text); errors name `name` and the line.
constraints::PointCloud LoadPointCloudData(const std::string& name);

/// The embedded files themselves (generated at build time).
std::span<const EmbeddedFile> EmbeddedPackageFiles();

}  // namespace dac::diagrams
