#pragma once
// [k]×, the matrix of the cross product: [k]× v = k × v. Private to systems/constraints.

#include <Eigen/Core>

namespace dac::constraints::internal {

inline Eigen::Matrix3d CrossMatrix(const Eigen::Vector3d& k) {
  Eigen::Matrix3d s;
  s << 0.0, -k.z(), k.y(), k.z(), 0.0, -k.x(), -k.y(), k.x(), 0.0;
  return s;
}

}  // namespace dac::constraints::internal
