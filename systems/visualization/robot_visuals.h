#pragma once
/// RobotVisuals — the visual geometry of a robot, read from the <visual> elements of its URDF
/// (urdfdom) for a viewer: per link, in RobotModel::link_names() order, the list of shapes with
/// their origin in the link frame and their colour.
///
///   box{size}  cylinder{radius, length} (along the visual frame's z, as URDF)  sphere{radius}
///   mesh{vertices, triangle indices}: read with assimp, triangulated, identical positions
///        merged, the URDF scale applied, in the visual frame
///   placeholder{size}: a mesh file that is missing or that assimp cannot read becomes a box
///        (side: the link's extent, i.e. the longest offset of its child joints, at least
///        0.05 m) and a warning naming the file goes to RobotVisuals::warnings (and stderr)
///
/// Mesh file names: package://<pkg>/<path> and relative paths resolve against the URDF's folder
/// (package://<pkg>/<path> as <urdf folder>/<path>, then <urdf folder>/../<path>); file:// and
/// absolute paths are used as they are. Colour: the visual's material (inline or a named
/// top-level <material>), else kDefaultColor.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "dac/systems/multibody/robot_model.h"

namespace dac::visualization {

enum class VisualShape { kBox, kCylinder, kSphere, kMesh, kPlaceholder };
/// "box", "cylinder", "sphere", "mesh", "placeholder" (the "shape" of the scene message).
const char* ToString(VisualShape shape);

/// One visual of a link.
struct Visual {
  VisualShape shape = VisualShape::kBox;
  Eigen::Vector3d size = Eigen::Vector3d::Zero();  ///< box and placeholder: edge lengths (m)
  double radius = 0.0;                             ///< cylinder and sphere (m)
  double length = 0.0;                             ///< cylinder, along z (m)
  std::vector<double> vertices;                    ///< mesh: x, y, z, … (m, scale applied)
  std::vector<std::uint32_t> indices;              ///< mesh: i, j, k per triangle
  std::string file;                                ///< mesh and placeholder: the resolved file
  Eigen::Matrix4d origin = Eigen::Matrix4d::Identity();  ///< pose in the link frame
  Eigen::Vector4d color{0.7, 0.7, 0.7, 1.0};             ///< r, g, b, a in [0, 1]
};

inline const Eigen::Vector4d kDefaultColor{0.7, 0.7, 0.7, 1.0};
inline constexpr double kPlaceholderMinimumSize = 0.05;  ///< m

struct LinkVisuals {
  std::string name;
  std::vector<Visual> visuals;  ///< empty for a link without <visual>
};

struct RobotVisuals {
  std::vector<LinkVisuals> links;     ///< RobotModel::link_names() order
  std::vector<std::string> warnings;  ///< one per mesh replaced by a placeholder, naming the file
};

/// Reads the visuals of `urdf_path` for the links of `model` (loaded from the same file).
/// Throws std::runtime_error naming the file when it cannot be read or parsed, and
/// std::invalid_argument naming the link when a link of `model` is not in the file.
RobotVisuals LoadRobotVisuals(const std::string& urdf_path, const multibody::RobotModel& model);
/// The same from URDF text: `urdf_path` names it in errors, and relative mesh names resolve
/// against `mesh_dir` (as against the URDF's folder above).
RobotVisuals ParseRobotVisuals(const std::string& urdf_xml, const std::string& urdf_path,
                               const std::filesystem::path& mesh_dir,
                               const multibody::RobotModel& model);

}  // namespace dac::visualization
