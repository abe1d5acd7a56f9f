#pragma once
/// AddCompensatedField, AddCompensatedCloudField — the constraint field of a sensed surface,
/// compensated for the sensor's latency: the sub-diagrams that the scenarios put between what the
/// sensor delivers and the controller.
///
/// A tracked rigid body (the LWR scenarios, simulated and deployed):
///   measured (PointCloud: the body's reference points, timestamp = capture time)
///     → predictor (SurfaceMotionPredictor: the body's rigid motion, predicted to now)
///     → field (MetaballField over predictor.template, moved by predictor.frame_motion)
///   predictor.uncertainty → margin (UncertaintyMargin: m ≈ k σ) → field.threshold
///
/// A sampled surface that deforms (planar_unknown's phantom):
///   measured (PointCloud: the surface's points, the same ones each frame, capture-stamped)
///     → predictor (CloudMotionPredictor: every point predicted to now, with its rates)
///     → field (MetaballField over predictor.cloud)
///   predictor.uncertainty → margin → field.threshold
///
/// The field then carries the prediction's rates (eq. 15's ∂f/∂t terms: the controller should
/// use its feed-forward) and the margin's moving threshold (the zero set ≈ m further out).

#include <array>
#include <string>
#include <string_view>
#include <utility>

#include <Eigen/Core>

#include "dac/systems/constraints/cloud_motion_predictor.h"
#include "dac/systems/constraints/implicit_field.h"
#include "dac/systems/constraints/metaball_field.h"
#include "dac/systems/constraints/point_cloud.h"
#include "dac/systems/constraints/surface_motion_predictor.h"
#include "dac/systems/constraints/uncertainty_margin.h"
#include "dac/systems/framework/diagram_builder.h"
#include "dac/systems/framework/option_fields.h"

namespace dac::diagrams {

/// The predictor's defaults for a tracked rigid surface: a constant-acceleration filter whose
/// white jerk (0.1 m²/s⁵) follows the LWR phantom's fastest studied motion (2 cm at 0.9 Hz:
/// jerk amplitude 0.6 m/s³) and whose 10 µm per frame is what a fit over many tracked points
/// leaves of their noise (e.g. 0.2 mm per point over the phantom's 1681 points: 5 µm).
constraints::SurfaceMotionPredictorOptions DefaultSurfacePredictorOptions();

/// Whether a scenario compensates: kAuto where its sensor path has a latency to compensate (the
/// paper's runs, whose tracker lags by a few ms, stay eq. 17 on the last frame), kOff never,
/// kOn always.
enum class CompensationMode { kAuto, kOff, kOn };

/// The `compensation` config section of the scenarios that track a surface.
struct CompensationConfig {
  CompensationMode mode = CompensationMode::kAuto;
  /// Whether it compensates, given the latency its sensor path is known to have (s).
  bool Enabled(double latency) const {
    return mode == CompensationMode::kOn || (mode == CompensationMode::kAuto && latency > 0.0);
  }
  constraints::SurfaceMotionPredictorOptions predictor = DefaultSurfacePredictorOptions();
  /// Use the prediction's rates as eq. (15)'s feed-forward (ẋ_IF^des, ẍ_IF^des); false: eq. (17)
  /// on the predicted surface (the feedback alone, as the paper's unknown-motion controller).
  bool feed_forward = true;
  double margin_gain = 2.0;  ///< k (standard deviations)
  double max_margin = 5e-4;  ///< M (m); bounded by the controller's disengage level
};

/// The config's one key for both the mode and the predictor's model ("compensation.model"):
/// auto and off keep the default model; a model's name switches the compensation on with it.
enum class CompensationChoice { kAuto, kOff, kConstantAcceleration, kQuasiPeriodic };
inline constexpr std::array<std::pair<CompensationChoice, std::string_view>, 4>
    kCompensationChoiceNames{{{CompensationChoice::kAuto, "auto"},
                              {CompensationChoice::kOff, "off"},
                              {CompensationChoice::kConstantAcceleration, "constant_acceleration"},
                              {CompensationChoice::kQuasiPeriodic, "quasi_periodic"}}};
CompensationChoice CompensationChoiceOf(const CompensationConfig& config);
void SetCompensationChoice(CompensationChoice choice, CompensationConfig* config);

/// The choice's name (kCompensationChoiceNames).
std::string CompensationModelName(const CompensationConfig& config);
/// Sets the mode and the model from a name; throws std::invalid_argument listing the names.
void SetCompensationModel(const std::string& name, CompensationConfig* config);

/// The fields of CompensationConfig, their ranges (option_fields.h): model (the choice above),
/// feed_forward, the predictor's fields in the same section, margin_gain, max_margin.
template <class V>
void VisitFields(V& v, CompensationConfig& c) {
  using systems::Limits;
  CompensationChoice choice = CompensationChoiceOf(c);
  v.Choice("model", choice, kCompensationChoiceNames);
  SetCompensationChoice(choice, &c);
  v.Boolean("feed_forward", c.feed_forward);
  VisitFields(v, c.predictor);
  v.Number("margin_gain", c.margin_gain, Limits::NonNegative());
  v.Number("max_margin", c.max_margin, Limits::Positive());
}

struct CompensatedField {
  constraints::SurfaceMotionPredictor* predictor = nullptr;
  constraints::UncertaintyMargin* margin = nullptr;
  constraints::MetaballField* field = nullptr;
};

/// Adds "predictor", "margin" and "field" (names prefixed by `prefix`) and connects `measured`.
/// body: the template's points; reference: the points `measured` delivers (3×M) in the same
/// pose. The margin's gradient scale is measured on the template's field along `outward` from
/// `inside` (a point of the forbidden region, e.g. a template point); min_threshold is the level
/// the margin's threshold must stay above (the controller's disengage level).
CompensatedField AddCompensatedField(systems::DiagramBuilder* builder,
                                     const systems::OutputPortOf<constraints::PointCloud>& measured,
                                     const constraints::PointCloud& body,
                                     const Eigen::Matrix3Xd& reference,
                                     const constraints::ImplicitFieldOptions& field_options,
                                     const CompensationConfig& config,
                                     const Eigen::Vector3d& inside, const Eigen::Vector3d& outward,
                                     double min_threshold, const std::string& prefix = "");

struct CompensatedCloudField {
  constraints::CloudMotionPredictor* predictor = nullptr;
  constraints::UncertaintyMargin* margin = nullptr;
  constraints::MetaballField* field = nullptr;
};

/// Adds "predictor", "margin" and "field" (names prefixed by `prefix`) for a sampled surface
/// whose frames carry the points of `reference` (the surface at rest), in its order, and
/// connects `measured`. inside, outward and min_threshold as for AddCompensatedField, on the
/// reference's field. The predictor's options are config.predictor's (its measurement_sigma
/// is then one point's noise, not a fit's).
CompensatedCloudField AddCompensatedCloudField(
    systems::DiagramBuilder* builder,
    const systems::OutputPortOf<constraints::PointCloud>& measured,
    const constraints::PointCloud& reference,
    const constraints::ImplicitFieldOptions& field_options, const CompensationConfig& config,
    const Eigen::Vector3d& inside, const Eigen::Vector3d& outward, double min_threshold,
    const std::string& prefix = "");

}  // namespace dac::diagrams
