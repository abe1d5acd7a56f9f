#pragma once
/// BruteForceIndex — the reference NeighbourIndex (neighbour_index.h): every query tests all N
/// points. O(N) build (a copy), O(N) query. Used to check the other indices and as the baseline
/// of the benchmarks.

#include <cmath>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "dac/systems/constraints/neighbour_index.h"

namespace dac::constraints {

/// The nearest of the 3×N points to x by a scan of all of them, O(N) (+inf, kNone when N = 0 or
/// x is not finite). BruteForceIndex::Nearest, and ImplicitField between re-indexings.
NearestPoint ScanNearest(const Eigen::Ref<const Eigen::Matrix3Xd>& points,
                         const Eigen::Vector3d& x);

class BruteForceIndex {
 public:
  BruteForceIndex() = default;
  /// Same as Build(positions, radius).
  BruteForceIndex(const Eigen::Ref<const Eigen::Matrix3Xd>& positions, double radius);

  /// Copies the 3×N positions. Throws std::invalid_argument unless radius is finite and > 0.
  void Build(const Eigen::Ref<const Eigen::Matrix3Xd>& positions, double radius);

  double radius() const { return radius_; }
  std::size_t size() const { return static_cast<std::size_t>(points_.cols()); }

  /// visit(i, x − xᵢ, ‖x − xᵢ‖²) for every i with ‖x − xᵢ‖² < R². Allocates nothing.
  template <class Visitor>
  void ForEachWithin(const Eigen::Vector3d& x, Visitor&& visit) const {
    const double* p = points_.data();
    const Eigen::Index n = points_.cols();
    for (Eigen::Index i = 0; i < n; ++i, p += 3) {
      const double dx = x[0] - p[0];
      const double dy = x[1] - p[1];
      const double dz = x[2] - p[2];
      const double r2 = SquaredDistance(dx, dy, dz);
      if (r2 < radius2_) visit(static_cast<std::uint32_t>(i), Eigen::Vector3d(dx, dy, dz), r2);
    }
  }

  /// Nearest point at any distance; O(N).
  NearestPoint Nearest(const Eigen::Vector3d& x) const;

 private:
  Eigen::Matrix3Xd points_;
  double radius_ = 0.0;
  double radius2_ = 0.0;
};

}  // namespace dac::constraints
