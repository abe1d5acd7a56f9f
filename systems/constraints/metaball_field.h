#pragma once
/// MetaballField — the block that turns a point cloud into the metaball constraint field of the
/// paper (Petersen & Rodriguez y Baena, §III.A, eqs. (1)–(3)):
///
///   f(x, t) = T − Σᵢ ψ(‖x − xᵢ(t)‖),   T = ψ(r_min),   ψ the Wendland kernel of radius R
///
///   input:   cloud (PointCloud)
///            frame_motion (FrameMotion; only with
///                          with_frame_motion_input): the cloud is a body's template in its
///                          own frame, moved by this rigid motion (MarkerTemplateSource's
///                          template and frame_motion outputs)
///            threshold (vector[3]: T, Ṫ, T̈; only with inputs.threshold): the threshold's
///                          path, e.g. UncertaintyMargin's (T below ψ(r_min) moves the zero
///                          set outward; ImplicitField::SetThresholdMotion)
///   output:  field (ImplicitField)
///   state:   none
///
///   The output value IS an ImplicitField (spatial index + cloud snapshot): the calc rebuilds it
///   in place (ImplicitField::Rebuild, buffers reused), and it depends on the cloud input only,
///   so the framework's cache rebuilds it exactly when the cloud changes (a fixed cloud: once; a
///   40 Hz sensor: at 40 Hz; a phantom with continuous state: at every new state). With
///   options.skin > 0 a rebuild keeps the index while the points stay within the skin.
///   With a frame_motion input a new motion only moves the field's frame (O(1), no rebuild);
///   the index is rebuilt only when the cloud itself changes (a fixed template: once). A
///   threshold input likewise only sets the field's T(t) (O(1), no rebuild).
///   Consumers query it with Evaluate / ValueAndGradient (f, ∇f, ∇²f and, for clouds with
///   velocities and accelerations, ∂f/∂t, ∂∇f/∂t, ∂²f/∂t², the known-motion terms of eqs.
///   (15)–(16)).
///
/// Bad input: an empty cloud gives a field with FieldSample::empty set (f = T everywhere); a
/// cloud with more than options.max_points points makes the evaluation throw std::length_error.
/// Non-finite points never reach the block (PointCloud's NonFinitePolicy). Bad options (R ≤ 0,
/// r_min ∉ (0, R), an unknown index kind) throw std::invalid_argument at construction, naming
/// the option and its value.

#include <cstdint>
#include <optional>

#include "dac/systems/constraints/implicit_field.h"
#include "dac/systems/constraints/point_cloud.h"
#include "dac/systems/framework/leaf_system.h"

namespace dac::constraints {

/// The optional inputs of a MetaballField.
struct MetaballFieldInputs {
  bool frame_motion = false;  ///< declare "frame_motion"
  bool threshold = false;     ///< declare "threshold"
};

class MetaballField final : public systems::LeafSystem {
 public:
  explicit MetaballField(const ImplicitFieldOptions& options = {},
                         bool with_frame_motion_input = false);
  MetaballField(const ImplicitFieldOptions& options, const MetaballFieldInputs& inputs);

  const systems::InputPortOf<PointCloud>& get_cloud_input_port() const { return cloud_; }
  /// Only with with_frame_motion_input; otherwise throws std::logic_error naming the block.
  const systems::InputPortOf<FrameMotion>& get_frame_motion_input_port() const;
  /// Only with inputs.threshold; otherwise throws std::logic_error naming the block.
  const systems::InputPortOf<Eigen::VectorXd>& get_threshold_input_port() const;
  const systems::OutputPortOf<ImplicitField>& get_field_output_port() const { return field_; }
  const ImplicitFieldOptions& options() const { return options_; }

  /// How many times the field was (re)built in `context` (this block's context): a diagnostic
  /// for tests and benchmarks.
  std::int64_t num_rebuilds(const systems::Context& context) const;

 private:
  void CalcField(const systems::Context& context, ImplicitField* field) const;
  void CalcMovedField(const systems::Context& context, ImplicitField* field) const;
  std::optional<systems::InputPortOf<FrameMotion>> DeclareFrameMotionInput(bool declare);
  std::optional<systems::InputPortOf<Eigen::VectorXd>> DeclareThresholdInput(bool declare);
  systems::OutputPortOf<ImplicitField> DeclareFieldOutput();

  ImplicitFieldOptions options_;
  systems::InputPortOf<PointCloud> cloud_;
  std::optional<systems::InputPortOf<FrameMotion>> frame_motion_;
  std::optional<systems::InputPortOf<Eigen::VectorXd>> threshold_;
  int rebuild_counter_ = -1;
  // With a frame_motion or threshold input: a cache entry that depends on the cloud only and counts
  // its own recomputations (the cloud's revision), and the revision the field was last built from.
  int cloud_revision_ = -1;
  int built_revision_ = -1;
  systems::OutputPortOf<ImplicitField> field_;
};

}  // namespace dac::constraints
