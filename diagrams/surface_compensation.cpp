#include "dac/diagrams/surface_compensation.h"

#include <stdexcept>

namespace dac::diagrams {

constraints::SurfaceMotionPredictorOptions DefaultSurfacePredictorOptions() {
  constraints::SurfaceMotionPredictorOptions o;
  o.filter.model = constraints::MotionModel::kConstantAcceleration;
  o.filter.measurement_sigma = 1e-5;
  o.filter.jerk_psd = 0.1;
  return o;
}

CompensationChoice CompensationChoiceOf(const CompensationConfig& config) {
  if (config.mode == CompensationMode::kAuto) return CompensationChoice::kAuto;
  if (config.mode == CompensationMode::kOff) return CompensationChoice::kOff;
  return config.predictor.filter.model == constraints::MotionModel::kQuasiPeriodic
             ? CompensationChoice::kQuasiPeriodic
             : CompensationChoice::kConstantAcceleration;
}

void SetCompensationChoice(CompensationChoice choice, CompensationConfig* config) {
  using constraints::MotionModel;
  switch (choice) {
    case CompensationChoice::kAuto:
    case CompensationChoice::kOff:
      config->mode =
          choice == CompensationChoice::kAuto ? CompensationMode::kAuto : CompensationMode::kOff;
      config->predictor.filter.model = MotionModel::kConstantAcceleration;
      return;
    case CompensationChoice::kConstantAcceleration:
    case CompensationChoice::kQuasiPeriodic:
      config->mode = CompensationMode::kOn;
      config->predictor.filter.model = choice == CompensationChoice::kQuasiPeriodic
                                           ? MotionModel::kQuasiPeriodic
                                           : MotionModel::kConstantAcceleration;
      return;
  }
  throw std::invalid_argument("SetCompensationChoice: not a CompensationChoice");
}

std::string CompensationModelName(const CompensationConfig& config) {
  const CompensationChoice choice = CompensationChoiceOf(config);
  for (const auto& [c, name] : kCompensationChoiceNames) {
    if (c == choice) return std::string(name);
  }
  return "unknown";
}

void SetCompensationModel(const std::string& name, CompensationConfig* config) {
  std::string names;
  for (const auto& [choice, n] : kCompensationChoiceNames) {
    if (n == name) return SetCompensationChoice(choice, config);
    names += (names.empty() ? "" : ", ") + std::string(n);
  }
  throw std::invalid_argument("compensation model '" + name + "' is not one of " + names);
}

namespace {

// The margin on a body's own field: s₀ = ‖∇f‖ on its zero set (measured once, at rest).
constraints::UncertaintyMargin* AddMargin(systems::DiagramBuilder* b,
                                          const constraints::PointCloud& body,
                                          const constraints::ImplicitFieldOptions& field_options,
                                          const CompensationConfig& config,
                                          const Eigen::Vector3d& inside,
                                          const Eigen::Vector3d& outward, double min_threshold,
                                          const std::string& name) {
  const constraints::ImplicitField body_field(body, field_options);
  constraints::UncertaintyMarginOptions margin_options;
  margin_options.gain = config.margin_gain;
  margin_options.max_margin = config.max_margin;
  margin_options.nominal_threshold = body_field.nominal_threshold();
  margin_options.gradient_scale =
      constraints::UncertaintyMargin::GradientScaleAlong(body_field, inside, outward);
  margin_options.min_threshold = min_threshold;
  return b->AddNamedSystem<constraints::UncertaintyMargin>(name, margin_options);
}

}  // namespace

CompensatedField AddCompensatedField(systems::DiagramBuilder* b,
                                     const systems::OutputPortOf<constraints::PointCloud>& measured,
                                     const constraints::PointCloud& body,
                                     const Eigen::Matrix3Xd& reference,
                                     const constraints::ImplicitFieldOptions& field_options,
                                     const CompensationConfig& config,
                                     const Eigen::Vector3d& inside, const Eigen::Vector3d& outward,
                                     double min_threshold, const std::string& prefix) {
  CompensatedField out;
  out.predictor = b->AddNamedSystem<constraints::SurfaceMotionPredictor>(
      prefix + "predictor", body, reference, config.predictor);
  b->Connect(measured, out.predictor->get_measured_input_port());
  out.margin =
      AddMargin(b, body, field_options, config, inside, outward, min_threshold, prefix + "margin");
  b->Connect(out.predictor->get_uncertainty_output_port(),
             out.margin->get_uncertainty_input_port());
  out.field = b->AddNamedSystem<constraints::MetaballField>(
      prefix + "field", field_options,
      constraints::MetaballFieldInputs{.frame_motion = true, .threshold = true});
  b->Connect(out.predictor->get_template_output_port(), out.field->get_cloud_input_port());
  b->Connect(out.predictor->get_frame_motion_output_port(),
             out.field->get_frame_motion_input_port());
  b->Connect(out.margin->get_threshold_output_port(), out.field->get_threshold_input_port());
  return out;
}

CompensatedCloudField AddCompensatedCloudField(
    systems::DiagramBuilder* b, const systems::OutputPortOf<constraints::PointCloud>& measured,
    const constraints::PointCloud& reference,
    const constraints::ImplicitFieldOptions& field_options, const CompensationConfig& config,
    const Eigen::Vector3d& inside, const Eigen::Vector3d& outward, double min_threshold,
    const std::string& prefix) {
  CompensatedCloudField out;
  out.predictor = b->AddNamedSystem<constraints::CloudMotionPredictor>(prefix + "predictor",
                                                                       reference, config.predictor);
  b->Connect(measured, out.predictor->get_measured_input_port());
  out.margin = AddMargin(b, reference, field_options, config, inside, outward, min_threshold,
                         prefix + "margin");
  b->Connect(out.predictor->get_uncertainty_output_port(),
             out.margin->get_uncertainty_input_port());
  out.field = b->AddNamedSystem<constraints::MetaballField>(
      prefix + "field", field_options, constraints::MetaballFieldInputs{.threshold = true});
  b->Connect(out.predictor->get_cloud_output_port(), out.field->get_cloud_input_port());
  b->Connect(out.margin->get_threshold_output_port(), out.field->get_threshold_input_port());
  return out;
}

}  // namespace dac::diagrams
