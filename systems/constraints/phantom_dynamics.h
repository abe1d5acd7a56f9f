#pragma once
/// PhantomDynamics — the soft gel brain phantom of the paper's LWR experiment (Petersen &
/// Rodriguez y Baena, §III.D): a gel surface pushed from below by a linear actuator, moving
/// about 1 cm at about 0.45 Hz. It is the known-motion case: the block outputs the true surface
/// points with their velocities and accelerations, which MetaballField turns into ∂f/∂t, ∂∇f/∂t
/// and ∂²f/∂t² for the feed-forward of eqs. (15)–(16).
///
///   input:   actuator (vector[1], actuator displacement u, m)
///   outputs: cloud (PointCloud: N surface points, velocities,
///                   accelerations; timestamp = t)
///            markers (vector[3M]: M marker points on the surface,
///                     [x₀ y₀ z₀ x₁ …], what the Optotrak tracked)
///            displacement (vector[2]: z, ż)
///   state:   continuous x = (z, ż): displacement of the gel patch centre along the normal
///
///   gel dynamics   z̈ = ω²(u − z) − 2ζω ż                 (ω natural frequency, ζ damping ratio)
///   surface        xᵢ = pᵢ + z wᵢ n,  ẋᵢ = ż wᵢ n,  ẍᵢ = z̈ wᵢ n
///                  pᵢ the rest surface (a flat rectangle, or a spherical dome with its apex at
///                  the centre), n the patch normal, wᵢ = w(ρᵢ) the shape of the deformation:
///                  w(ρ) = w_rim + (1 − w_rim) cos²(πρ/2) for ρ ≤ 1, w_rim beyond
///                  (ρ the normalised in-plane radius: (u/a, v/b) for the rectangle, |(u,v)|/a for
///                  the dome), so w = 1 at the centre, w_rim at the rim, C¹ everywhere.
///
///   The default ω = 2π·5 rad/s, ζ = 0.7 make the gel follow a 0.45 Hz actuator with gain
///   ≈ 1.000 (and ≈ 7° lag): a 1 cm actuator sinusoid moves the centre ≈ 1 cm, as in §III.D.
///
///   Prerequisites: markers and displacement depend on xc only; cloud on time (its timestamp),
///   xc and the actuator input (through z̈ in the accelerations), so the block has direct
///   feedthrough from actuator to cloud (and only to cloud).
///   Evaluation allocates nothing once the output is sized (PointCloud::Refill).
///
/// Errors (std::invalid_argument naming the option and its value): ω ≤ 0, ζ < 0, a half extent
/// or spacing ≤ 0, a patch of more than 4·10⁶ points, dome_radius < half_width, rim_fraction ∉
/// [0, 1], a zero or non-finite normal, a non-finite centre, no markers, or a marker outside the
/// patch.

#include <array>
#include <cmath>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "dac/systems/constraints/point_cloud.h"
#include "dac/systems/framework/leaf_system.h"
#include "dac/systems/framework/option_fields.h"

namespace dac::constraints {

enum class PhantomShape { kRectangle, kDome };
inline constexpr std::array<std::pair<PhantomShape, std::string_view>, 2> kPhantomShapeNames{
    {{PhantomShape::kRectangle, "rectangle"}, {PhantomShape::kDome, "dome"}}};

struct PhantomOptions {
  double natural_frequency = 2.0 * 3.14159265358979323846 * 5.0;  ///< ω, rad/s
  double damping_ratio = 0.7;                                     ///< ζ
  PhantomShape shape = PhantomShape::kRectangle;
  double half_width = 0.02;   ///< a: half extent along the first tangent (dome: base radius), m
  double half_length = 0.02;  ///< b: half extent along the second tangent (rectangle only), m
  double dome_radius = 0.05;  ///< radius of the dome's sphere, m (≥ half_width)
  double spacing = 0.002;     ///< grid spacing of the surface points, m
  double rim_fraction = 0.2;  ///< w_rim, the deformation at the rim relative to the centre
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();   ///< patch centre (the dome's apex), m
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< displacement direction (normalised)
  /// Marker points in tangent coordinates (u, v) (m), inside the patch. Default: two markers
  /// 1 cm either side of the centre along the first tangent.
  std::vector<Eigen::Vector2d> marker_offsets = {Eigen::Vector2d(-0.01, 0.0),
                                                 Eigen::Vector2d(0.01, 0.0)};
  double initial_displacement = 0.0;  ///< z(0), m
  double initial_velocity = 0.0;      ///< ż(0), m/s
  std::string frame = "world";        ///< frame name given to the output cloud
};

/// The fields of PhantomOptions, their ranges and rules (systems/framework/option_fields.h).
template <class V>
void VisitFields(V& v, PhantomOptions& p) {
  using systems::Limits;
  v.Number("natural_frequency", p.natural_frequency, Limits::Positive());
  v.Number("damping_ratio", p.damping_ratio, Limits::NonNegative());
  v.Choice("shape", p.shape, kPhantomShapeNames);
  v.Number("half_width", p.half_width, Limits::Positive());
  v.Number("half_length", p.half_length, Limits::Positive());
  v.Number("dome_radius", p.dome_radius, Limits::Positive());
  v.Check(p.shape != PhantomShape::kDome || p.dome_radius >= p.half_width, "dome_radius",
          "= " + systems::FormatOptionNumber(p.dome_radius) + " is smaller than half_width = " +
              systems::FormatOptionNumber(p.half_width) + " (the dome's base radius)");
  v.Number("spacing", p.spacing, Limits::Positive());
  v.Number("rim_fraction", p.rim_fraction, Limits::Closed(0.0, 1.0));
  v.Vector3("centre", p.centre);
  v.Vector3("normal", p.normal);
  v.Check(p.normal.norm() > 0.0, "normal", "must not be the zero vector");
  Eigen::MatrixXd offsets(2, static_cast<Eigen::Index>(p.marker_offsets.size()));
  for (std::size_t k = 0; k < p.marker_offsets.size(); ++k) {
    offsets.col(static_cast<Eigen::Index>(k)) = p.marker_offsets[k];
  }
  v.Matrix("marker_offsets", offsets, 2);
  p.marker_offsets.clear();
  for (Eigen::Index k = 0; k < offsets.cols(); ++k) p.marker_offsets.emplace_back(offsets.col(k));
  v.Check(!p.marker_offsets.empty(), "marker_offsets", "is empty (need at least 1 marker)");
  for (std::size_t k = 0; k < p.marker_offsets.size(); ++k) {
    const Eigen::Vector2d& m = p.marker_offsets[k];
    const double tol = 1e-12;
    v.Check(p.shape == PhantomShape::kRectangle
                ? std::abs(m.x()) <= p.half_width + tol && std::abs(m.y()) <= p.half_length + tol
                : m.norm() <= p.half_width + tol,
            "marker_offsets[" + std::to_string(k) + "]", "lies outside the patch");
  }
  v.Number("initial_displacement", p.initial_displacement);
  v.Number("initial_velocity", p.initial_velocity);
  v.String("frame", p.frame);
}

class PhantomDynamics final : public systems::LeafSystem {
 public:
  explicit PhantomDynamics(const PhantomOptions& options = {});

  const systems::InputPortOf<Eigen::VectorXd>& get_actuator_input_port() const { return actuator_; }
  const systems::OutputPortOf<PointCloud>& get_cloud_output_port() const { return cloud_output_; }
  const systems::OutputPortOf<Eigen::VectorXd>& get_markers_output_port() const {
    return markers_output_;
  }
  const systems::OutputPortOf<Eigen::VectorXd>& get_displacement_output_port() const {
    return displacement_output_;
  }

  const PhantomOptions& options() const { return options_; }
  int num_points() const { return static_cast<int>(rest_.cols()); }
  int num_markers() const { return static_cast<int>(marker_rest_.cols()); }
  /// The rest surface pᵢ (3×N) and the shape weights wᵢ (N).
  const Eigen::Matrix3Xd& rest_positions() const { return rest_; }
  const Eigen::VectorXd& weights() const { return weights_; }
  /// Orthonormal frame of the patch: tangents t₁ (u axis), t₂ (v axis) and the normal n.
  const Eigen::Vector3d& tangent_u() const { return tangent_u_; }
  const Eigen::Vector3d& tangent_v() const { return tangent_v_; }
  const Eigen::Vector3d& normal() const { return normal_; }

  /// The markers' rest points (3×M, in the order of options().marker_offsets): the reference a
  /// marker fit of the phantom's template needs.
  const Eigen::Matrix3Xd& marker_rest_positions() const { return marker_rest_; }
  /// The rest surface point at tangent coordinates (u, v) and the shape weight there (no checks).
  Eigen::Vector3d RestPoint(double u, double v) const;
  double Weight(double u, double v) const;

 private:
  void DoCalcTimeDerivatives(const systems::Context& context,
                             Eigen::Ref<Eigen::VectorXd> derivatives) const final;
  double Acceleration(double u, double z, double zdot) const;
  void CalcCloud(const systems::Context& context, PointCloud* cloud) const;
  void CalcMarkers(const systems::Context& context, Eigen::VectorXd* markers) const;
  void CalcDisplacement(const systems::Context& context, Eigen::VectorXd* displacement) const;
  /// Sets the patch frame, the rest surface and the markers from options_; returns the model
  /// value of "cloud" (at rest, of its final size).
  PointCloud BuildSurface();

  PhantomOptions options_;
  Eigen::Vector3d normal_, tangent_u_, tangent_v_;
  Eigen::Matrix3Xd rest_;
  Eigen::VectorXd weights_;
  Eigen::Matrix3Xd marker_rest_;
  Eigen::VectorXd marker_weights_;
  systems::InputPortOf<Eigen::VectorXd> actuator_;
  systems::OutputPortOf<PointCloud> cloud_output_;
  systems::OutputPortOf<Eigen::VectorXd> markers_output_;
  systems::OutputPortOf<Eigen::VectorXd> displacement_output_;
};

}  // namespace dac::constraints
