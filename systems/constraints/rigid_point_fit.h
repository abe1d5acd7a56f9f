#pragma once
/// RigidPointFit — the rigid motion of a body from measured points that correspond to its
/// reference points (tracked markers, or a tracked cloud), and the rates of that motion from the
/// points' velocities and accelerations: the transform xᵢ = R (pᵢ − c_ref) + c of
/// MarkerTemplateSource (Petersen & Rodriguez y Baena, §III.A, §III.D) and SurfaceMotionPredictor.
///
///   c = mean mₖ, c_ref = mean of the reference points rₖ
///     M = 1    R = I (translation only)
///     M = 2    R = the minimal rotation taking d_ref = r₁ − r₀ to d = m₁ − m₀ (Rodrigues); the
///              rotation about the axis is unobservable and taken as zero
///     M ≥ 3    least-squares rigid fit (Kabsch): H = Σ (rₖ − c_ref)(mₖ − c)ᵀ = U S Vᵀ,
///              R = V diag(1, 1, det(V Uᵀ)) Uᵀ
///   rates      Ṙ, R̈ as documented in marker_template_source.h (exact for rigid motion).
///
/// Errors (std::invalid_argument naming the value, prefixed by the owner's name): no reference
/// points, non-finite ones, M = 2 coincident, M ≥ 3 collinear.

#include <limits>
#include <string>

#include <Eigen/Core>

namespace dac::constraints {

/// A rigid transform x ↦ R (p − c_ref) + c and its rate.
struct MarkerTransform {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();           ///< R
  Eigen::Matrix3d rotation_rate = Eigen::Matrix3d::Zero();          ///< Ṙ
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();               ///< c
  Eigen::Vector3d centroid_velocity = Eigen::Vector3d::Zero();      ///< ċ
  Eigen::Matrix3d rotation_acceleration = Eigen::Matrix3d::Zero();  ///< R̈
  Eigen::Vector3d centroid_acceleration = Eigen::Vector3d::Zero();  ///< c̈
  double time = -std::numeric_limits<double>::infinity();           ///< when it was measured
  bool valid = false;                                               ///< from real markers
};

class RigidPointFit {
 public:
  /// reference: 3×M, M ≥ 1. `owner` prefixes the error messages (e.g. "MarkerTemplateSource").
  RigidPointFit(Eigen::Matrix3Xd reference, const std::string& owner);

  /// The transform fitted to measured points (3M), velocities and accelerations (3M or size 0;
  /// accelerations need velocities and M != 2). Returns false (and leaves *out unchanged) when an
  /// entry is non-finite or, for M = 2, the two measured points coincide. Allocates nothing.
  /// Throws std::invalid_argument on sizes, naming them.
  bool Fit(const Eigen::Ref<const Eigen::VectorXd>& markers,
           const Eigen::Ref<const Eigen::VectorXd>& velocities,
           const Eigen::Ref<const Eigen::VectorXd>& accelerations, MarkerTransform* out) const;

  int num_points() const { return static_cast<int>(reference_.cols()); }
  const Eigen::Matrix3Xd& reference() const { return reference_; }
  const Eigen::Vector3d& reference_centroid() const { return reference_centroid_; }

 private:
  Eigen::Matrix3Xd reference_;
  Eigen::Vector3d reference_centroid_;
  Eigen::Vector3d reference_axis_;  // M = 2: unit d_ref
};

}  // namespace dac::constraints
