#include "dac/diagrams/package_data.h"

#include <fstream>
#include <sstream>
#include <stdexcept>

#include "dac/systems/constraints/point_cloud_io.h"

namespace dac::diagrams {

bool IsPackageUri(std::string_view name) { return name.starts_with(kPackagePrefix); }

std::vector<std::string> PackageUris() {
  std::vector<std::string> uris;
  for (const EmbeddedFile& f : EmbeddedPackageFiles()) {
    uris.push_back(std::string(kPackagePrefix) + std::string(f.path));
  }
  return uris;
}

std::string_view PackageFile(std::string_view uri) {
  if (IsPackageUri(uri)) {
    const std::string_view path = uri.substr(kPackagePrefix.size());
    if (const EmbeddedFile* f = systems::FindEmbeddedFile(EmbeddedPackageFiles(), path)) {
      return f->bytes;
    }
  }
  throw std::invalid_argument("'" + std::string(uri) + "' is not a file of the dac package (" +
                              systems::EmbeddedFileNames(EmbeddedPackageFiles(), kPackagePrefix) +
                              ")");
}

std::string ReadDataFile(const std::string& name) {
  if (IsPackageUri(name)) return std::string(PackageFile(name));
  std::ifstream in(name, std::ios::binary);
  if (!in) throw std::invalid_argument("'" + name + "' cannot be opened");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw std::invalid_argument("'" + name + "' cannot be read");
  return text.str();
}

multibody::RobotModel LoadRobotModel(const std::string& urdf,
                                     const multibody::RobotModelOptions& options) {
  if (!IsPackageUri(urdf)) return multibody::RobotModel::FromUrdfFile(urdf, options);
  return multibody::RobotModel::FromUrdfString(std::string(PackageFile(urdf)), options, urdf);
}

constraints::PointCloud LoadPointCloudData(const std::string& name) {
  if (!IsPackageUri(name)) return constraints::LoadPointCloud(name);
  if (!name.ends_with(".xyz")) {
    throw std::invalid_argument("'" + name + "': an embedded point cloud is .xyz text");
  }
  return constraints::ParseXyz(PackageFile(name), name);
}

}  // namespace dac::diagrams
