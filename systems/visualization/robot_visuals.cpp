#include "dac/systems/visualization/robot_visuals.h"

#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <urdf_parser/urdf_parser.h>
#include <assimp/Importer.hpp>

#include <algorithm>
#include <array>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <stdexcept>

#include <Eigen/Geometry>

namespace dac::visualization {
namespace fs = std::filesystem;
namespace {

Eigen::Matrix4d ToMatrix(const urdf::Pose& pose) {
  const Eigen::Quaterniond rotation(pose.rotation.w, pose.rotation.x, pose.rotation.y,
                                    pose.rotation.z);
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() = rotation.normalized().toRotationMatrix();
  m.topRightCorner<3, 1>() = Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z);
  return m;
}

// package://<pkg>/<path>: <dir>/<path>, then <dir>/../<path>; file://<p>: p; relative: <dir>/<p>.
fs::path ResolveMesh(const std::string& name, const fs::path& dir) {
  const std::string package = "package://";
  const std::string file = "file://";
  if (name.rfind(package, 0) == 0) {
    const std::string rest = name.substr(package.size());
    const std::size_t slash = rest.find('/');
    const fs::path inside =
        slash == std::string::npos ? fs::path(rest) : fs::path(rest.substr(slash + 1));
    for (const fs::path& candidate : {dir / inside, dir.parent_path() / inside}) {
      if (fs::exists(candidate)) return candidate;
    }
    return dir / inside;
  }
  const fs::path p = name.rfind(file, 0) == 0 ? fs::path(name.substr(file.size())) : fs::path(name);
  return p.is_absolute() ? p : dir / p;
}

// Triangles of every mesh of the file, identical positions merged, scaled. Empty `error` on
// success.
void LoadMesh(const fs::path& file, const Eigen::Vector3d& scale, Visual* visual,
              std::string* error) {
  if (!fs::is_regular_file(file)) {
    *error = "no such file";
    return;
  }
  Assimp::Importer importer;
  const aiScene* scene =
      importer.ReadFile(file.string(), aiProcess_Triangulate | aiProcess_JoinIdenticalVertices |
                                           aiProcess_PreTransformVertices);
  if (scene == nullptr) {
    *error = std::string("assimp cannot read it: ") + importer.GetErrorString();
    return;
  }
  std::map<std::array<float, 3>, std::uint32_t> index_of;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* mesh = scene->mMeshes[m];
    std::vector<std::uint32_t> local(mesh->mNumVertices);
    for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
      const aiVector3D& p = mesh->mVertices[v];
      auto [it, inserted] =
          index_of.try_emplace({p.x, p.y, p.z}, static_cast<std::uint32_t>(index_of.size()));
      if (inserted) {
        visual->vertices.insert(visual->vertices.end(),
                                {scale.x() * p.x, scale.y() * p.y, scale.z() * p.z});
      }
      local[v] = it->second;
    }
    for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
      const aiFace& face = mesh->mFaces[f];
      if (face.mNumIndices != 3) continue;  // points and lines: nothing to draw
      for (int i = 0; i < 3; ++i) visual->indices.push_back(local[face.mIndices[i]]);
    }
  }
  if (visual->indices.empty()) *error = "the file holds no triangles";
}

// The link's extent: the longest offset of its child joints (at least the minimum size).
double LinkExtent(const urdf::Link& link) {
  double extent = 0.0;
  for (const auto& joint : link.child_joints) {
    const urdf::Vector3& p = joint->parent_to_joint_origin_transform.position;
    extent = std::max(extent, Eigen::Vector3d(p.x, p.y, p.z).norm());
  }
  return std::max(extent, kPlaceholderMinimumSize);
}

}  // namespace

const char* ToString(VisualShape shape) {
  switch (shape) {
    case VisualShape::kBox:
      return "box";
    case VisualShape::kCylinder:
      return "cylinder";
    case VisualShape::kSphere:
      return "sphere";
    case VisualShape::kMesh:
      return "mesh";
    case VisualShape::kPlaceholder:
      return "placeholder";
  }
  return "unknown";
}

RobotVisuals LoadRobotVisuals(const std::string& urdf_path, const multibody::RobotModel& model) {
  std::ifstream in(urdf_path, std::ios::binary);
  if (!in) throw std::runtime_error("LoadRobotVisuals: cannot open '" + urdf_path + "'");
  std::ostringstream text;
  text << in.rdbuf();
  return ParseRobotVisuals(text.str(), urdf_path, fs::absolute(fs::path(urdf_path)).parent_path(),
                           model);
}

RobotVisuals ParseRobotVisuals(const std::string& urdf_xml, const std::string& urdf_path,
                               const std::filesystem::path& dir,
                               const multibody::RobotModel& model) {
  const urdf::ModelInterfaceSharedPtr urdf = urdf::parseURDF(urdf_xml);
  if (!urdf) {
    throw std::runtime_error("LoadRobotVisuals: urdfdom cannot parse '" + urdf_path + "'");
  }

  RobotVisuals out;
  for (const std::string& name : model.link_names()) {
    const urdf::LinkConstSharedPtr link = urdf->getLink(name);
    if (!link) {
      throw std::invalid_argument("LoadRobotVisuals: link '" + name + "' of model '" +
                                  model.name() + "' is not in '" + urdf_path + "'");
    }
    LinkVisuals& lv = out.links.emplace_back();
    lv.name = name;
    std::vector<urdf::VisualSharedPtr> visuals = link->visual_array;
    if (visuals.empty() && link->visual) visuals.push_back(link->visual);
    for (const auto& v : visuals) {
      if (!v || !v->geometry) continue;
      Visual visual;
      visual.origin = ToMatrix(v->origin);
      urdf::MaterialSharedPtr material = v->material;
      if (!material && !v->material_name.empty()) material = urdf->getMaterial(v->material_name);
      visual.color = material ? Eigen::Vector4d(material->color.r, material->color.g,
                                                material->color.b, material->color.a)
                              : kDefaultColor;
      switch (v->geometry->type) {
        case urdf::Geometry::BOX: {
          const auto& box = static_cast<const urdf::Box&>(*v->geometry);
          visual.shape = VisualShape::kBox;
          visual.size = Eigen::Vector3d(box.dim.x, box.dim.y, box.dim.z);
          break;
        }
        case urdf::Geometry::CYLINDER: {
          const auto& cylinder = static_cast<const urdf::Cylinder&>(*v->geometry);
          visual.shape = VisualShape::kCylinder;
          visual.radius = cylinder.radius;
          visual.length = cylinder.length;
          break;
        }
        case urdf::Geometry::SPHERE: {
          visual.shape = VisualShape::kSphere;
          visual.radius = static_cast<const urdf::Sphere&>(*v->geometry).radius;
          break;
        }
        case urdf::Geometry::MESH: {
          const auto& mesh = static_cast<const urdf::Mesh&>(*v->geometry);
          const fs::path file = ResolveMesh(mesh.filename, dir);
          visual.file = file.string();
          visual.shape = VisualShape::kMesh;
          std::string error;
          LoadMesh(file, Eigen::Vector3d(mesh.scale.x, mesh.scale.y, mesh.scale.z), &visual,
                   &error);
          if (!error.empty()) {
            visual.shape = VisualShape::kPlaceholder;
            visual.vertices.clear();
            visual.indices.clear();
            visual.size = Eigen::Vector3d::Constant(LinkExtent(*link));
            std::string warning = "LoadRobotVisuals: mesh '" + mesh.filename + "' of link '" +
                                  name + "' (" + visual.file + "): " + error +
                                  "; shown as a placeholder box";
            std::cerr << warning << "\n";
            out.warnings.push_back(std::move(warning));
          }
          break;
        }
      }
      lv.visuals.push_back(std::move(visual));
    }
  }
  return out;
}

}  // namespace dac::visualization
