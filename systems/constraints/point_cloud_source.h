#pragma once
/// PointCloudSource — a fixed point cloud: the registered mesh vertices or scanned points of a
/// static anatomy (paper §III.A, §III.D: a CT-registered mesh), read once from a file or given
/// as a value.
///
///   inputs:  none
///   output:  cloud (PointCloud)
///   state:   none
///
///   The output depends on nothing: it is computed once per context and every downstream cache
///   (e.g. MetaballField) is built once.
///
/// Files: .xyz/.txt/.csv, .ply, or any mesh assimp reads (vertices), through LoadPointCloud
/// (point_cloud_io.h), whose errors (file and line/byte) propagate from the constructor.

#include <filesystem>

#include "dac/systems/constraints/point_cloud.h"
#include "dac/systems/framework/leaf_system.h"

namespace dac::constraints {

class PointCloudSource final : public systems::LeafSystem {
 public:
  explicit PointCloudSource(PointCloud cloud);
  /// Loads `file` with LoadPointCloud(file, policy).
  explicit PointCloudSource(const std::filesystem::path& file,
                            NonFinitePolicy policy = NonFinitePolicy::kReject);

  const systems::OutputPortOf<PointCloud>& get_cloud_output_port() const { return cloud_output_; }
  const PointCloud& cloud() const { return cloud_; }

 private:
  void CalcCloud(const systems::Context& context, PointCloud* out) const;

  PointCloud cloud_;
  systems::OutputPortOf<PointCloud> cloud_output_;
};

}  // namespace dac::constraints
