#pragma once
/// ImplicitField — the metaball constraint field of the paper, eqs. (2)–(3), as a snapshot: it
/// owns one PointCloud and a spatial index over it, built once per cloud (constant model), and
/// answers queries that write into caller-owned FieldSample structs (nothing allocated).
///
///   f(x, t)  = T − Σᵢ ψ(‖x − xᵢ(t)‖),   T = ψ(r_min)                       eqs. (2), (3)
///   f > 0 outside, f = 0 on the constraint surface, f < 0 in the forbidden region; every x
///   within r_min of some xᵢ has f ≤ 0 (ψ decreases on [0, R]).
///
/// With dᵢ = x − xᵢ, rᵢ = ‖dᵢ‖, g = ψ′(r)/r, h = g′(r)/r (WendlandKernel), vᵢ = ẋᵢ, aᵢ = ẍᵢ:
///
///   ∇f        = −Σ g dᵢ
///   ∇²f       = −Σ (g I + h dᵢ dᵢᵀ)
///   ∂f/∂t     =  Σ g (dᵢ·vᵢ)                                   (used by eq. 11)
///   ∂(∇f)/∂t  =  Σ (h (dᵢ·vᵢ) dᵢ + g vᵢ)                       (used by eq. 16)
///   ∂²f/∂t²   =  Σ (g (dᵢ·aᵢ − ‖vᵢ‖²) − h (dᵢ·vᵢ)²)            (used by eq. 16)
///
/// Only points with ‖dᵢ‖ < R contribute. The time derivatives are those of the snapshot at
/// cloud().timestamp() with each point moving as xᵢ + vᵢ τ + ½ aᵢ τ²; they are zero (and
/// has_motion false) when the cloud has no velocities. An empty cloud gives f = T, zero
/// derivatives and empty = true. A non-finite x gives NaN in every numeric field.
///
/// Frame motion (SetFrameMotion): the stored points qᵢ may be those of a rigid body's own frame,
/// moved into the world as xᵢ = R qᵢ + c (a CT template tracked by markers). A query then maps
/// x to y = Rᵀ (x − c) and evaluates the body-frame field f_b there, so a moving body costs
/// nothing to rebuild: with ẏ = Ṙᵀ (x − c) − Rᵀ ċ and ÿ = R̈ᵀ (x − c) − 2 Ṙᵀ ċ − Rᵀ c̈,
///
///   f = f_b(y),  ∇f = R ∇f_b,  ∇²f = R ∇²f_b Rᵀ,  ∂f/∂t = ∇f_b·ẏ + ∂f_b/∂t
///   ∂(∇f)/∂t = Ṙ ∇f_b + R (∇²f_b ẏ + ∂(∇f_b)/∂t)
///   ∂²f/∂t²  = ẏᵀ ∇²f_b ẏ + 2 ∂(∇f_b)/∂t·ẏ + ∇f_b·ÿ + ∂²f_b/∂t²
///
/// (the body-frame terms ∂f_b/∂t … are those of the cloud's own velocities, usually none). For
/// a rigid motion these equal the sums above over the moved points xᵢ with ẋᵢ = Ṙ qᵢ + ċ and
/// ẍᵢ = R̈ qᵢ + c̈ (tested); distances, hence neighbours and nearest_distance, are unchanged.
///
/// Moving threshold (SetThresholdMotion): T may follow a path T(t) with rates Ṫ, T̈ (an
/// uncertainty margin: T below ψ(r_min) moves the zero set outward, away from the points). Then
///
///   f = T(t) − Σ ψ,   ∂f/∂t += Ṫ,   ∂²f/∂t² += T̈                    (eqs. 2–3, 11, 16)
///
/// and ∇f, ∇²f are unchanged, so the tasks built on the sample see the threshold's motion as a
/// motion of the surface (eqs. 13–17 stay consistent).
///
/// Cost: Evaluate is O(points within ~R) with the hash grid (O(N) with kBruteForce); building is
/// O(N) (grid) or O(N log N) (k-d tree). NearestDistance is O(neighbours) near the cloud and at
/// most O(N) far from it (see SpatialHashGrid::Nearest). Within the skin (the points moved since
/// the index was built, by at most δ) it asks the index for the nearest anchor a, then tests the
/// current points of every anchor within ‖x − xₐ‖ + δ of x, which holds the nearest current point
/// (its anchor is at most δ farther): the same point and distance as a scan of all N, at the cost
/// of a query; beyond the index's radius R (1 + s) it scans.

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <string_view>
#include <utility>
#include <variant>

#include <Eigen/Core>

#include "dac/systems/constraints/brute_force_index.h"
#include "dac/systems/constraints/kd_tree_index.h"
#include "dac/systems/constraints/point_cloud.h"
#include "dac/systems/constraints/spatial_hash_grid.h"
#include "dac/systems/constraints/wendland_kernel.h"
#include "dac/systems/framework/option_fields.h"

namespace dac::constraints {

enum class IndexKind { kHashGrid, kKdTree, kBruteForce };
inline constexpr std::array<std::pair<IndexKind, std::string_view>, 3> kIndexKindNames{
    {{IndexKind::kHashGrid, "hash_grid"},
     {IndexKind::kKdTree, "kd_tree"},
     {IndexKind::kBruteForce, "brute_force"}}};

struct ImplicitFieldOptions {
  double radius = 0.005;  ///< R, radius of effect of each point (m); > 0
  double r_min = 0.0025;  ///< minimum protection distance (m), 0 < r_min < R; T = ψ(r_min)
  std::size_t max_points = 2'000'000;  ///< larger clouds are rejected (std::length_error)
  IndexKind index = IndexKind::kHashGrid;
  /// Verlet skin, as a fraction s of R (>= 0; 0: off). The index is built over the points as
  /// they were (the anchors aᵢ) with radius R (1 + s); a Rebuild with a cloud of the same size
  /// whose every point is within s R of its anchor keeps the index (O(N) check, no build), and
  /// queries test the current points exactly, so a slowly moving cloud (a phantom, a sensor
  /// frame after frame) is rebuilt only when it has moved s R. Costs queries ~(1 + s)³ more
  /// candidates.
  double skin = 0.0;
};

/// The fields of ImplicitFieldOptions, their ranges and rules (systems/framework/option_fields.h).
template <class V>
void VisitFields(V& v, ImplicitFieldOptions& f) {
  using systems::Limits;
  v.Number("radius", f.radius, Limits::Positive());
  v.Number("r_min", f.r_min, Limits::Positive());
  v.Check(f.r_min < f.radius, "r_min",
          "must be smaller than radius (" + systems::FormatOptionNumber(f.radius) + "), got " +
              systems::FormatOptionNumber(f.r_min));
  v.Integer("max_points", f.max_points);
  v.Choice("index", f.index, kIndexKindNames);
  v.Number("skin", f.skin, Limits::NonNegative());
}

/// Everything a query returns. Written in place by ImplicitField::Evaluate.
struct FieldSample {
  double f = 0.0;                                          ///< f(x, t), eq. (2)
  Eigen::Vector3d gradient = Eigen::Vector3d::Zero();      ///< ∇f (1/m)
  Eigen::Matrix3d hessian = Eigen::Matrix3d::Zero();       ///< ∇²f (1/m²), symmetric
  double df_dt = 0.0;                                      ///< ∂f/∂t (1/s)
  Eigen::Vector3d dgradient_dt = Eigen::Vector3d::Zero();  ///< ∂(∇f)/∂t (1/(m s))
  double d2f_dt2 = 0.0;                                    ///< ∂²f/∂t² (1/s²)
  int neighbours = 0;                                      ///< points with ‖x − xᵢ‖ < R
  double nearest_distance = std::numeric_limits<double>::infinity();  ///< within R, else +inf
  bool empty = true;                                                  ///< the cloud has no points
  bool has_motion = false;  ///< the time derivatives are meaningful (cloud has velocities)
};

/// Where the cloud's own frame is and how it moves: a stored point q is at x = R q + c, with
/// ẋ = Ṙ q + ċ and ẍ = R̈ q + c̈. The default is the identity, at rest.
struct FrameMotion {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();              ///< R, a rotation
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();               ///< c (m)
  Eigen::Matrix3d rotation_rate = Eigen::Matrix3d::Zero();             ///< Ṙ (1/s)
  Eigen::Vector3d translation_rate = Eigen::Vector3d::Zero();          ///< ċ (m/s)
  Eigen::Matrix3d rotation_acceleration = Eigen::Matrix3d::Zero();     ///< R̈ (1/s²)
  Eigen::Vector3d translation_acceleration = Eigen::Vector3d::Zero();  ///< c̈ (m/s²)
  /// The rates are known: samples then have has_motion set, as for a cloud with velocities.
  bool has_rates = false;
};

/// A path of the threshold T(t): its value now and its first two time derivatives.
struct ThresholdMotion {
  double value = 0.0;         ///< T (> 0)
  double rate = 0.0;          ///< Ṫ (1/s)
  double acceleration = 0.0;  ///< T̈ (1/s²)
};

class ImplicitField {
 public:
  /// Builds the index over `cloud`. Throws std::invalid_argument for R ≤ 0 or r_min ∉ (0, R)
  /// (naming the value), std::length_error when cloud.size() > options.max_points (naming both).
  ImplicitField(PointCloud cloud, const ImplicitFieldOptions& options);

  /// The field of an empty cloud (f = T everywhere, `empty` set): a cheap default state, e.g. the
  /// model value of a MetaballField output. Same option errors as above.
  explicit ImplicitField(const ImplicitFieldOptions& options = {});

  /// Replaces the cloud and rebuilds the index, reusing the index buffers. Same errors as the
  /// constructor; on error the field is unchanged. The const& overload copies into the stored
  /// cloud, reusing its buffers too (no allocation when the point count and motion flags are
  /// unchanged and the index buffers are large enough).
  void Rebuild(const PointCloud& cloud);
  void Rebuild(PointCloud&& cloud);

  /// Moves the cloud's frame (see the header comment); O(1), the index is not rebuilt. Kept
  /// across Rebuild. Throws std::invalid_argument, naming the member, for a non-finite entry or
  /// a rotation that is not orthonormal with det +1 (to 1e-9); on error nothing changes.
  void SetFrameMotion(const FrameMotion& motion);
  const FrameMotion& frame_motion() const { return motion_; }
  /// Moves the threshold (see the header comment); O(1), the index is not rebuilt. Kept across
  /// Rebuild. Throws std::invalid_argument, naming the member and its value, for a non-finite
  /// entry or a value outside (0, ψ(0)]; on error nothing changes.
  void SetThresholdMotion(const ThresholdMotion& threshold);
  /// The cloud's points in the world, R qᵢ + c (allocates: for plots and logs, not a tick).
  Eigen::Matrix3Xd WorldPositions() const;

  /// Full query at x: f, ∇f, ∇²f and (with motion) the time derivatives. Allocates nothing.
  void Evaluate(const Eigen::Vector3d& x, FieldSample* out) const;
  FieldSample Evaluate(const Eigen::Vector3d& x) const {
    FieldSample s;
    Evaluate(x, &s);
    return s;
  }
  /// f and ∇f only (the cheapest query that a controller needs). Allocates nothing.
  void ValueAndGradient(const Eigen::Vector3d& x, double* f, Eigen::Vector3d* gradient) const;
  /// f only.
  double Value(const Eigen::Vector3d& x) const;

  /// Evaluate at each column of xs into out (out.size() must equal xs.cols(), else
  /// std::invalid_argument naming both sizes).
  void EvaluateBatch(const Eigen::Ref<const Eigen::Matrix3Xd>& xs,
                     std::span<FieldSample> out) const;

  /// Distance from x to the nearest cloud point at any range (+inf for an empty cloud), with that
  /// point's index. Allocates nothing.
  NearestPoint NearestDistance(const Eigen::Vector3d& x) const;

  /// The stored cloud, in its own frame (the world unless a frame motion is set).
  const PointCloud& cloud() const { return cloud_; }
  const WendlandKernel& kernel() const { return kernel_; }
  const ImplicitFieldOptions& options() const { return options_; }
  double radius() const { return kernel_.radius(); }
  double threshold() const { return threshold_; }  ///< T now, eq. (3) (ψ(r_min) unless moved)
  double nominal_threshold() const { return nominal_threshold_; }            ///< ψ(r_min), eq. (3)
  double threshold_rate() const { return threshold_rate_; }                  ///< Ṫ
  double threshold_acceleration() const { return threshold_acceleration_; }  ///< T̈
  /// How many times the index was built (a Rebuild within the skin keeps it): diagnostics.
  std::int64_t num_index_builds() const { return index_builds_; }

 private:
  using Index = std::variant<SpatialHashGrid, KdTreeIndex, BruteForceIndex>;

  /// x in the cloud's own frame, y = Rᵀ (x − c) (x itself without a frame motion).
  Eigen::Vector3d ToBody(const Eigen::Vector3d& x) const {
    return moved_ ? Eigen::Vector3d(motion_.rotation.transpose() * (x - motion_.translation)) : x;
  }
  bool StillWithinSkin(const Eigen::Matrix3Xd& positions);
  void BuildIndex(const Eigen::Matrix3Xd& positions);
  /// With a skin, the current points for the queries' exact test (the index has a larger
  /// radius); else null (the index's own distances are exact).
  const double* current_positions() const {
    return options_.skin > 0.0 ? cloud_.positions().data() : nullptr;
  }

  ImplicitFieldOptions options_;
  WendlandKernel kernel_;
  double nominal_threshold_;
  double threshold_;
  double threshold_rate_ = 0.0;
  double threshold_acceleration_ = 0.0;
  PointCloud cloud_;
  Index index_;
  FrameMotion motion_;
  bool moved_ = false;  ///< motion_ is not the identity at rest: queries map to the body frame
  // With options_.skin > 0: the positions the index was built over, and whether the cloud's
  // points are still exactly those (else queries test the current points).
  Eigen::Matrix3Xd anchors_;
  bool anchored_exactly_ = true;
  double anchor_drift_ = 0.0;  ///< δ: the largest distance of a current point from its anchor
  std::int64_t index_builds_ = 0;
};

}  // namespace dac::constraints
