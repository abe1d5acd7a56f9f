#include "dac/systems/constraints/brute_force_index.h"

namespace dac::constraints {

BruteForceIndex::BruteForceIndex(const Eigen::Ref<const Eigen::Matrix3Xd>& positions,
                                 double radius) {
  Build(positions, radius);
}

void BruteForceIndex::Build(const Eigen::Ref<const Eigen::Matrix3Xd>& positions, double radius) {
  internal::CheckIndexArguments("BruteForceIndex", positions.cols(), radius);
  points_ = positions;
  radius_ = radius;
  radius2_ = radius * radius;
}

NearestPoint ScanNearest(const Eigen::Ref<const Eigen::Matrix3Xd>& points,
                         const Eigen::Vector3d& x) {
  NearestPoint best;
  double best2 = std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < points.cols(); ++i) {
    const double r2 =
        SquaredDistance(x[0] - points(0, i), x[1] - points(1, i), x[2] - points(2, i));
    if (r2 < best2) {
      best2 = r2;
      best.index = static_cast<std::uint32_t>(i);
    }
  }
  if (best.index != NearestPoint::kNone) best.distance = std::sqrt(best2);
  return best;
}

NearestPoint BruteForceIndex::Nearest(const Eigen::Vector3d& x) const {
  return ScanNearest(points_, x);
}

}  // namespace dac::constraints
