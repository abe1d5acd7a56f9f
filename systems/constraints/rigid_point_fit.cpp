#include "dac/systems/constraints/rigid_point_fit.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <Eigen/SVD>

#include "dac/systems/constraints/internal/cross_matrix.h"

namespace dac::constraints {
namespace {

using internal::CrossMatrix;

[[noreturn]] void Bad(const std::string& owner, const std::string& what) {
  throw std::invalid_argument(owner + ": " + what);
}

Eigen::Matrix3Xd CheckedReference(Eigen::Matrix3Xd reference, const std::string& owner) {
  if (reference.cols() < 1) Bad(owner, "reference_markers has 0 markers (need M >= 1)");
  if (!reference.allFinite()) {
    std::ostringstream msg;
    msg << "reference_markers are not finite:\n" << reference;
    Bad(owner, msg.str());
  }
  return reference;
}

// The reference's geometry: 2 markers must not coincide, 3 or more must not be collinear.
// Returns the unit axis d_ref for M = 2 (zero otherwise).
Eigen::Vector3d CheckedAxis(const Eigen::Matrix3Xd& reference, const Eigen::Vector3d& centroid,
                            const std::string& owner) {
  const Eigen::Index m = reference.cols();
  const double scale = (reference.colwise() - centroid).norm() + 1e-300;
  if (m == 2) {
    const Eigen::Vector3d d = reference.col(1) - reference.col(0);
    if (d.norm() <= 1e-12 * std::max(1.0, reference.cwiseAbs().maxCoeff())) {
      std::ostringstream msg;
      msg << "the 2 reference markers coincide (distance " << d.norm() << " m)";
      Bad(owner, msg.str());
    }
    return d.normalized();
  }
  if (m >= 3) {
    const Eigen::Matrix3Xd q = reference.colwise() - centroid;
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(q * q.transpose());
    const Eigen::Vector3d s = svd.singularValues();
    if (!(s[1] > 1e-12 * s[0]) || scale < 1e-12) {
      std::ostringstream msg;
      msg << "the " << m << " reference markers are collinear (covariance singular values "
          << s.transpose() << "); use 2 markers for a line";
      Bad(owner, msg.str());
    }
  }
  return Eigen::Vector3d::Zero();
}

}  // namespace

RigidPointFit::RigidPointFit(Eigen::Matrix3Xd reference, const std::string& owner)
    : reference_(CheckedReference(std::move(reference), owner)),
      reference_centroid_(reference_.rowwise().mean()),
      reference_axis_(CheckedAxis(reference_, reference_centroid_, owner)) {}

bool RigidPointFit::Fit(const Eigen::Ref<const Eigen::VectorXd>& markers,
                        const Eigen::Ref<const Eigen::VectorXd>& velocities,
                        const Eigen::Ref<const Eigen::VectorXd>& accelerations,
                        MarkerTransform* out) const {
  const Eigen::Index m = reference_.cols();
  if (markers.size() != 3 * m || (velocities.size() != 0 && velocities.size() != 3 * m) ||
      (accelerations.size() != 0 &&
       (accelerations.size() != 3 * m || velocities.size() == 0 || m == 2))) {
    std::ostringstream msg;
    msg << "RigidPointFit::Fit: markers has " << markers.size() << " entries, velocities "
        << velocities.size() << " and accelerations " << accelerations.size() << ", expected "
        << 3 * m << " (3 x " << m
        << " markers; velocities may be empty; accelerations may be empty, and need velocities "
           "and M != 2)";
    throw std::invalid_argument(msg.str());
  }
  if (!markers.allFinite() || !velocities.allFinite() || !accelerations.allFinite()) return false;
  const bool with_v = velocities.size() != 0;
  const bool with_a = accelerations.size() != 0;
  Eigen::Vector3d cddot = Eigen::Vector3d::Zero();
  if (with_a) {
    for (Eigen::Index k = 0; k < m; ++k) cddot += accelerations.segment<3>(3 * k);
    cddot /= static_cast<double>(m);
  }
  Eigen::Matrix3d rotation_acceleration = Eigen::Matrix3d::Zero();
  const Eigen::Map<const Eigen::Matrix3Xd> mk(markers.data(), 3, m);
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  Eigen::Vector3d cdot = Eigen::Vector3d::Zero();
  for (Eigen::Index k = 0; k < m; ++k) {
    c += mk.col(k);
    if (with_v) cdot += velocities.segment<3>(3 * k);
  }
  c /= static_cast<double>(m);
  cdot /= static_cast<double>(m);
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d rate = Eigen::Matrix3d::Zero();
  if (m == 2) {
    // Minimal rotation taking â = d_ref/‖d_ref‖ to b̂ = d/‖d‖ (Rodrigues).
    const Eigen::Vector3d d = mk.col(1) - mk.col(0);
    const double len = d.norm();
    if (!(len > 0.0)) return false;  // coincident measured markers: no direction
    const Eigen::Vector3d& a = reference_axis_;
    const Eigen::Vector3d b = d / len;
    const Eigen::Vector3d k = a.cross(b);
    const double cosine = a.dot(b);
    Eigen::Vector3d bdot = Eigen::Vector3d::Zero();
    if (with_v) {
      const Eigen::Vector3d ddot = velocities.segment<3>(3) - velocities.segment<3>(0);
      bdot = (ddot - b * b.dot(ddot)) / len;
    }
    if (1.0 + cosine > 1e-9) {
      const Eigen::Matrix3d kx = CrossMatrix(k);
      const double inv = 1.0 / (1.0 + cosine);
      rotation += kx + kx * kx * inv;
      if (with_v) {
        const Eigen::Matrix3d kdot = CrossMatrix(a.cross(bdot));
        const double cdot_ab = a.dot(bdot);
        rate = kdot + (kdot * kx + kx * kdot) * inv - (kx * kx) * (cdot_ab * inv * inv);
      }
    } else {
      // Antiparallel: a half turn about an axis perpendicular to â (the minimal rotation is not
      // unique here); the rate keeps only the observable part ω = b̂ × ḃ.
      const Eigen::Vector3d e =
          (std::abs(a.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY());
      const Eigen::Vector3d axis = (e - a * a.dot(e)).normalized();
      rotation = 2.0 * axis * axis.transpose() - Eigen::Matrix3d::Identity();
      if (with_v) rate = CrossMatrix(b.cross(bdot)) * rotation;
    }
  } else if (m >= 3) {
    Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
    for (Eigen::Index k = 0; k < m; ++k) {
      h.noalias() += (reference_.col(k) - reference_centroid_) * (mk.col(k) - c).transpose();
    }
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
    const Eigen::Matrix3d& u = svd.matrixU();
    const Eigen::Matrix3d& v = svd.matrixV();
    Eigen::Vector3d diag(1.0, 1.0, (v * u.transpose()).determinant() < 0.0 ? -1.0 : 1.0);
    rotation = v * diag.asDiagonal() * u.transpose();  // Kabsch
    if (with_v) {
      Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();
      Eigen::Vector3d moment = Eigen::Vector3d::Zero();
      for (Eigen::Index k = 0; k < m; ++k) {
        const Eigen::Vector3d q = mk.col(k) - c;
        inertia += q.squaredNorm() * Eigen::Matrix3d::Identity() - q * q.transpose();
        moment += q.cross(velocities.segment<3>(3 * k) - cdot);
      }
      const Eigen::Vector3d omega = inertia.ldlt().solve(moment);
      rate = CrossMatrix(omega) * rotation;  // Ṙ = [ω]× R
      if (with_a) {
        Eigen::Vector3d moment_a = Eigen::Vector3d::Zero();
        for (Eigen::Index k = 0; k < m; ++k) {
          const Eigen::Vector3d q = mk.col(k) - c;
          moment_a +=
              q.cross(accelerations.segment<3>(3 * k) - cddot - omega.cross(omega.cross(q)));
        }
        const Eigen::Vector3d alpha = inertia.ldlt().solve(moment_a);
        const Eigen::Matrix3d w = CrossMatrix(omega);
        rotation_acceleration = (CrossMatrix(alpha) + w * w) * rotation;  // R̈ = ([α]× + [ω]×²) R
      }
    }
  }
  out->rotation = rotation;
  out->rotation_rate = rate;
  out->centroid = c;
  out->centroid_velocity = cdot;
  out->rotation_acceleration = rotation_acceleration;
  out->centroid_acceleration = cddot;
  out->valid = true;
  return true;
}

}  // namespace dac::constraints
