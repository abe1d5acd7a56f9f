#include "dac/systems/constraints/metaball_field.h"

#include <stdexcept>
#include <utility>

namespace dac::constraints {

using systems::Context;
using systems::DependencyTicket;

MetaballField::MetaballField(const ImplicitFieldOptions& options, bool with_frame_motion_input)
    : MetaballField(options, MetaballFieldInputs{.frame_motion = with_frame_motion_input}) {}

MetaballField::MetaballField(const ImplicitFieldOptions& options, const MetaballFieldInputs& inputs)
    : options_(options),
      cloud_(DeclareAbstractInputPort<PointCloud>("cloud", PointCloud())),
      frame_motion_(DeclareFrameMotionInput(inputs.frame_motion)),
      threshold_(DeclareThresholdInput(inputs.threshold)),
      field_(DeclareFieldOutput()) {}

std::optional<systems::InputPortOf<Eigen::VectorXd>> MetaballField::DeclareThresholdInput(
    bool declare) {
  if (!declare) return std::nullopt;
  return DeclareVectorInputPort("threshold", 3);
}

std::optional<systems::InputPortOf<FrameMotion>> MetaballField::DeclareFrameMotionInput(
    bool declare) {
  if (!declare) return std::nullopt;
  return DeclareAbstractInputPort<FrameMotion>("frame_motion", FrameMotion{});
}

systems::OutputPortOf<ImplicitField> MetaballField::DeclareFieldOutput() {
  // The model value validates the options (ImplicitField names the option and value).
  const ImplicitField model(options_);
  rebuild_counter_ = DeclareScratch<std::int64_t>(0);
  if (!frame_motion_ && !threshold_) {
    // Depends on the cloud only: rebuilt exactly when the cloud changes.
    return DeclareAbstractOutputPort<ImplicitField>("field", model, &MetaballField::CalcField,
                                                    {DependencyTicket::input(cloud_)});
  }
  // A cache value persists between recomputations, so incrementing it counts them: the
  // framework recomputes this entry exactly when the cloud input changes.
  cloud_revision_ = DeclareCacheEntry<std::int64_t>(
      "cloud_revision", 0, [](const Context&, std::int64_t* revision) { ++*revision; },
      {DependencyTicket::input(cloud_)});
  built_revision_ = DeclareScratch<std::int64_t>(0);  // revisions start at 1: not built yet
  const DependencyTicket cloud = DependencyTicket::cache_entry(cloud_revision_);
  systems::Prerequisites prerequisites{cloud};
  if (frame_motion_ && threshold_) {
    prerequisites = {cloud, DependencyTicket::input(*frame_motion_),
                     DependencyTicket::input(*threshold_)};
  } else if (frame_motion_) {
    prerequisites = {cloud, DependencyTicket::input(*frame_motion_)};
  } else {
    prerequisites = {cloud, DependencyTicket::input(*threshold_)};
  }
  return DeclareAbstractOutputPort<ImplicitField>("field", model, &MetaballField::CalcMovedField,
                                                  std::move(prerequisites));
}

const systems::InputPortOf<Eigen::VectorXd>& MetaballField::get_threshold_input_port() const {
  if (!threshold_) {
    throw std::logic_error("MetaballField '" + get_name() +
                           "': no 'threshold' input (made without inputs.threshold)");
  }
  return *threshold_;
}

const systems::InputPortOf<FrameMotion>& MetaballField::get_frame_motion_input_port() const {
  if (!frame_motion_) {
    throw std::logic_error("MetaballField '" + get_name() +
                           "': no 'frame_motion' input (made without with_frame_motion_input)");
  }
  return *frame_motion_;
}

void MetaballField::CalcField(const Context& context, ImplicitField* field) const {
  field->Rebuild(cloud_.Eval(context));  // eqs. (2)–(3): index over the new xᵢ(t)
  ++context.get_mutable_scratch<std::int64_t>(rebuild_counter_);
}

void MetaballField::CalcMovedField(const Context& context, ImplicitField* field) const {
  const std::int64_t revision = EvalCache<std::int64_t>(context, cloud_revision_);
  std::int64_t& built = context.get_mutable_scratch<std::int64_t>(built_revision_);
  if (built != revision) {
    CalcField(context, field);  // the template changed: index over its points (body frame)
    built = revision;
  }
  // xᵢ = R qᵢ + c: the field's frame follows the body, the index stays.
  if (frame_motion_) field->SetFrameMotion(frame_motion_->Eval(context));
  if (threshold_) {
    const Eigen::VectorXd& t = threshold_->Eval(context);
    try {
      field->SetThresholdMotion({.value = t[0], .rate = t[1], .acceleration = t[2]});
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("MetaballField '" + get_name() +
                                  "': input 'threshold': " + e.what());
    }
  }
}

std::int64_t MetaballField::num_rebuilds(const Context& context) const {
  return context.get_mutable_scratch<std::int64_t>(rebuild_counter_);
}

}  // namespace dac::constraints
