#pragma once
/// FieldAtToolSampler — the implicit constraint field sampled at the tool point, once per
/// evaluation, for every block that needs it (the IF task, the tangent task, the mode switch).
///
///   inputs:  "dynamics"       multibody::RobotDynamics (the tool point x)
///            "field"          constraints::ImplicitField
///   outputs: "field_at_tool"  FieldAtTool: f, ∇f, ∇²f and, with point velocities, ∂f/∂t,
///                             ∂∇f/∂t, ∂²f/∂t² at x (eq. 2; see field_at_tool.h)
///            "level_set"      vector[1]: f(x, t)
///            "nominal_level"  vector[1]: f(x, t) + T₀ − T(t), the level against the field's
///                             nominal threshold T₀ = ψ(r_min): f itself unless an uncertainty
///                             margin moves the threshold (ImplicitField::SetThresholdMotion).
///                             The mode switch reads it, so the margin moves the constraint
///                             surface out without moving where the tool engages and releases.
///   state:   none; the outputs are direct feedthrough of both inputs (one cached sample).

#include "dac/systems/constraints/implicit_field.h"
#include "dac/systems/control/field_at_tool.h"
#include "dac/systems/framework/leaf_system.h"
#include "dac/systems/multibody/robot_state.h"

namespace dac::control {

class FieldAtToolSampler final : public systems::LeafSystem {
 public:
  /// Throws std::invalid_argument for num_joints < 1.
  explicit FieldAtToolSampler(int num_joints);

  const systems::InputPortOf<multibody::RobotDynamics>& get_dynamics_input_port() const {
    return dynamics_;
  }
  const systems::InputPortOf<constraints::ImplicitField>& get_field_input_port() const {
    return field_;
  }
  const systems::OutputPortOf<FieldAtTool>& get_field_at_tool_output_port() const {
    return field_at_tool_;
  }
  const systems::OutputPortOf<Eigen::VectorXd>& get_level_set_output_port() const {
    return level_set_;
  }
  const systems::OutputPortOf<Eigen::VectorXd>& get_nominal_level_output_port() const {
    return nominal_level_;
  }

 private:
  systems::InputPortOf<multibody::RobotDynamics> dynamics_;
  systems::InputPortOf<constraints::ImplicitField> field_;
  systems::OutputPortOf<FieldAtTool> field_at_tool_;
  systems::OutputPortOf<Eigen::VectorXd> level_set_;
  systems::OutputPortOf<Eigen::VectorXd> nominal_level_;
};

}  // namespace dac::control
