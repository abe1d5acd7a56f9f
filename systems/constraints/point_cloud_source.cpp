#include "dac/systems/constraints/point_cloud_source.h"

#include <utility>

#include "dac/systems/constraints/point_cloud_io.h"

namespace dac::constraints {

using systems::Context;
using systems::DependencyTicket;

PointCloudSource::PointCloudSource(PointCloud cloud)
    : cloud_(std::move(cloud)),
      cloud_output_(DeclareAbstractOutputPort<PointCloud>(
          "cloud", cloud_, &PointCloudSource::CalcCloud, {DependencyTicket::nothing()})) {}

PointCloudSource::PointCloudSource(const std::filesystem::path& file, NonFinitePolicy policy)
    : PointCloudSource(LoadPointCloud(file, policy)) {}

void PointCloudSource::CalcCloud(const Context&, PointCloud* out) const { *out = cloud_; }

}  // namespace dac::constraints
