#pragma once
/// CartesianTangentTask — the 2-DOF Cartesian task in the tangent plane of the level set through
/// the tool point, J_pt of eq. (20), as a block (CartesianTangentTaskLaw).
///
///   inputs:  "dynamics"       multibody::RobotDynamics (x, ẋ, J, J̇q̇)
///            "field_at_tool"  FieldAtTool (FieldAtToolSampler): ∇f, ∇²f, ∂∇f/∂t at x
///            "target"         vector[9]: [x_des; ẋ_des; ẍ_des] (world frame); only with
///                             CartesianTargetSource::kInput (kToolPoint: x_des = x, no input)
///   outputs: "task"           TaskSpec 2×n {tᵢᵀ J, ṫᵢ·ẋ + tᵢ·J̇q̇, tᵢ·(ẍ_des + Kp(x_des − x) +
///                             Kd(ẋ_des − ẋ))}; inactive where ∇f ≈ 0 (no tangent plane)
///            "frame"          vector[9]: [n; t₁; t₂] used by the task (logging)
///   state:   abstract TangentFrame: the frame stored at the last update
///   events:  an initialization update and, every `frame_update_period` (if > 0), a periodic
///            unrestricted update: each stores the frame the outputs use at that instant
///
/// Frame continuity. The outputs use the minimal rotation of the stored frame onto the current
/// normal n = ∇f/‖∇f‖ (t₁ = normalise(t₁,stored − (t₁,stored·n) n), t₂ = n × t₁), which is
/// continuous in n. With periodic updates the stored frame follows the surface tick by tick, so
/// the basis turns continuously with it (a reseed happens only if the normal turns by ~90° within
/// one period). With frame_update_period = 0, t₁ is the projection of the frame stored at the
/// start, continuous except where n ∥ t₁. Either way Γ does not depend on the choice: the task's
/// rows span the tangent plane and its reference is tangential, so a rotation of the basis within
/// the plane rotates J, ẍ_ref and Λ together and leaves Jᵀ F unchanged; continuity matters only
/// for reading the components.

#include <optional>

#include "dac/systems/control/cartesian_tangent_task_law.h"
#include "dac/systems/control/cartesian_target.h"
#include "dac/systems/control/field_at_tool.h"
#include "dac/systems/control/tangent_frame.h"
#include "dac/systems/control/task_spec.h"
#include "dac/systems/framework/leaf_system.h"
#include "dac/systems/multibody/robot_state.h"

namespace dac::control {

class CartesianTangentTask final : public systems::LeafSystem {
 public:
  /// The initial stored frame: normal z, t₁ = x, t₂ = y (valid).
  static TangentFrame DefaultInitialFrame();

  /// Throws std::invalid_argument as CartesianTangentTaskLaw does, or for a frame_update_period
  /// that is negative or not finite.
  CartesianTangentTask(int num_joints, const CartesianTangentTaskLaw::Parameters& parameters,
                       double frame_update_period = 1e-3,
                       const TangentFrame& initial_frame = DefaultInitialFrame(),
                       CartesianTargetSource target_source = CartesianTargetSource::kInput);

  const systems::InputPortOf<multibody::RobotDynamics>& get_dynamics_input_port() const {
    return dynamics_;
  }
  const systems::InputPortOf<FieldAtTool>& get_field_at_tool_input_port() const {
    return field_at_tool_;
  }
  /// Throws std::logic_error with CartesianTargetSource::kToolPoint (there is no target input).
  const systems::InputPortOf<Eigen::VectorXd>& get_target_input_port() const;
  const systems::OutputPortOf<TaskSpec>& get_task_output_port() const { return task_; }
  const systems::OutputPortOf<Eigen::VectorXd>& get_frame_output_port() const { return frame_; }

  const CartesianTangentTaskLaw& law() const { return law_; }
  double frame_update_period() const { return period_; }
  CartesianTargetSource target_source() const { return target_source_; }

  /// The frame the outputs use now (cached) and the stored one (state).
  const TangentFrame& EvalFrame(const systems::Context& context) const;
  const TangentFrame& GetStoredFrame(const systems::Context& context) const;
  /// What the events do, for callers that step the block themselves: stores the current frame
  /// in `context` (this block's context).
  void UpdateFrameAt(systems::Context* context) const;

 private:
  CartesianTarget Target(const systems::Context& context) const;

  CartesianTangentTaskLaw law_;
  double period_;
  CartesianTargetSource target_source_;
  systems::InputPortOf<multibody::RobotDynamics> dynamics_;
  systems::InputPortOf<FieldAtTool> field_at_tool_;
  std::optional<systems::InputPortOf<Eigen::VectorXd>> target_;
  int frame_state_ = -1;
  int frame_cache_ = -1;
  systems::OutputPortOf<TaskSpec> task_;
  systems::OutputPortOf<Eigen::VectorXd> frame_;
};

}  // namespace dac::control
