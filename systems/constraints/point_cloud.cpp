#include "dac/systems/constraints/point_cloud.h"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace dac::constraints {
namespace {

std::string FormatColumn(const Eigen::Matrix3Xd& m, Eigen::Index i) {
  std::ostringstream s;
  s.precision(17);
  s << "(" << m(0, i) << ", " << m(1, i) << ", " << m(2, i) << ")";
  return s.str();
}

}  // namespace

PointCloud::PointCloud(Eigen::Matrix3Xd positions, NonFinitePolicy policy)
    : positions_(std::move(positions)) {
  Validate(policy);
}

PointCloud::PointCloud(Eigen::Matrix3Xd positions, Eigen::Matrix3Xd velocities,
                       Eigen::Matrix3Xd accelerations, NonFinitePolicy policy)
    : positions_(std::move(positions)),
      velocities_(std::move(velocities)),
      accelerations_(std::move(accelerations)) {
  const Eigen::Index n = positions_.cols();
  if (velocities_.cols() != 0 && velocities_.cols() != n) {
    std::ostringstream msg;
    msg << "PointCloud: velocities have " << velocities_.cols() << " columns, positions have " << n
        << " (velocities must be 3×N or absent)";
    throw std::invalid_argument(msg.str());
  }
  if (accelerations_.cols() != 0 && accelerations_.cols() != n) {
    std::ostringstream msg;
    msg << "PointCloud: accelerations have " << accelerations_.cols() << " columns, positions have "
        << n << " (accelerations must be 3×N or absent)";
    throw std::invalid_argument(msg.str());
  }
  if (accelerations_.cols() != 0 && velocities_.cols() == 0) {
    throw std::invalid_argument(
        "PointCloud: accelerations given without velocities (give zero velocities instead)");
  }
  Validate(policy);
}

PointCloud PointCloud::FromPoints(const std::vector<Eigen::Vector3d>& points,
                                  NonFinitePolicy policy) {
  Eigen::Matrix3Xd m(3, static_cast<Eigen::Index>(points.size()));
  for (std::size_t i = 0; i < points.size(); ++i) m.col(static_cast<Eigen::Index>(i)) = points[i];
  return PointCloud(std::move(m), policy);
}

void PointCloud::set_timestamp(double t) {
  if (!std::isfinite(t)) {
    std::ostringstream msg;
    msg << "PointCloud::set_timestamp: timestamp " << t << " is not finite";
    throw std::invalid_argument(msg.str());
  }
  timestamp_ = t;
}

void PointCloud::ThrowBadRefill(Eigen::Index n, bool with_velocities) {
  std::ostringstream msg;
  if (n < 0) {
    msg << "PointCloud::Refill: n = " << n << " points (must be >= 0)";
  } else {
    msg << "PointCloud::Refill: accelerations requested without velocities (with_velocities = "
        << with_velocities << ")";
  }
  throw std::invalid_argument(msg.str());
}

void PointCloud::Clear() {
  positions_.resize(3, 0);
  ClearMotion();
  dropped_ = 0;
}

void PointCloud::ClearMotion() {
  velocities_.resize(3, 0);
  accelerations_.resize(3, 0);
  has_velocities_ = false;
  has_accelerations_ = false;
}

namespace {

// Every number finite: x · 0 is 0 for a finite x and NaN for ±inf or NaN, so the sum is 0 exactly
// when all are. Eigen vectorises the sum (its allFinite, column by column, does not: a 2916-point
// cloud with its motion, checked at every re-evaluation, cost more than filling it).
bool AllFinite(const Eigen::Matrix3Xd& m) { return (m.array() * 0.0).sum() == 0.0; }

}  // namespace

void PointCloud::Validate(NonFinitePolicy policy) {
  const Eigen::Index n = positions_.cols();
  // Motion is "present" when given as 3×N; a 3×0 matrix for a 3×0 cloud is ambiguous and counts
  // as absent.
  has_velocities_ = velocities_.cols() == n && n > 0;
  has_accelerations_ = accelerations_.cols() == n && n > 0;
  const bool has_v = has_velocities_;
  const bool has_a = has_accelerations_;
  // The common case in one pass per matrix; the loop below finds, names or drops the bad points.
  if (AllFinite(positions_) && (!has_v || AllFinite(velocities_)) &&
      (!has_a || AllFinite(accelerations_))) {
    return;
  }
  Eigen::Index kept = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const char* what = nullptr;
    const Eigen::Matrix3Xd* m = nullptr;
    if (!positions_.col(i).allFinite()) {
      what = "position";
      m = &positions_;
    } else if (has_v && !velocities_.col(i).allFinite()) {
      what = "velocity";
      m = &velocities_;
    } else if (has_a && !accelerations_.col(i).allFinite()) {
      what = "acceleration";
      m = &accelerations_;
    }
    if (what != nullptr) {
      if (policy == NonFinitePolicy::kReject) {
        std::ostringstream msg;
        msg << "PointCloud: point " << i << " of " << n << " has a non-finite " << what << " "
            << FormatColumn(*m, i) << " (NonFinitePolicy::kReject)";
        throw std::invalid_argument(msg.str());
      }
      ++dropped_;
      continue;
    }
    if (kept != i) {
      positions_.col(kept) = positions_.col(i);
      if (has_v) velocities_.col(kept) = velocities_.col(i);
      if (has_a) accelerations_.col(kept) = accelerations_.col(i);
    }
    ++kept;
  }
  if (kept != n) {
    positions_.conservativeResize(3, kept);
    if (has_v) velocities_.conservativeResize(3, kept);
    if (has_a) accelerations_.conservativeResize(3, kept);
  }
}

}  // namespace dac::constraints
