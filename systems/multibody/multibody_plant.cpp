#include "dac/systems/multibody/multibody_plant.h"

#include <Eigen/Cholesky>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

#include "dac/systems/multibody/internal/workspace_scratch.h"

namespace dac::multibody {

using internal::WorkspaceScratch;
using systems::Context;

MultibodyPlant::MultibodyPlant(RobotModel model, const MultibodyPlantOptions& options)
    : SimulatedRobot("MultibodyPlant", model, options.initial_positions, options.initial_velocities,
                     options.joint_damping),
      model_(std::move(model)),
      n_(model_.num_joints()) {
  scratch_ = DeclareScratch(WorkspaceScratch(model_));
}

double MultibodyPlant::CalcKineticEnergy(const Context& root_or_own) const {
  const Context& context = GetMyContextFromRoot(root_or_own);
  const auto x = context.get_continuous_state();
  auto& scratch = context.get_mutable_scratch<WorkspaceScratch>(scratch_);
  return model_.KineticEnergy(scratch.workspace(), x.head(n_), x.tail(n_));
}

double MultibodyPlant::CalcPotentialEnergy(const Context& root_or_own) const {
  const Context& context = GetMyContextFromRoot(root_or_own);
  auto& scratch = context.get_mutable_scratch<WorkspaceScratch>(scratch_);
  return model_.PotentialEnergy(scratch.workspace(), context.get_continuous_state().head(n_));
}

void MultibodyPlant::DoCalcTimeDerivatives(const Context& context,
                                           Eigen::Ref<Eigen::VectorXd> derivatives) const {
  const auto x = context.get_continuous_state();
  const auto v = x.tail(n_);
  const Eigen::VectorXd& tau = EvalVectorInput(context, get_torque_input_port());
  Vector6d wrench = Vector6d::Zero();  // [torque; force] at the tool point, world frame
  if (const systems::AbstractValue* f =
          context.EvalInput(get_tool_force_input_port().get_index())) {
    wrench.tail<3>() = f->get_value_unchecked<Eigen::VectorXd>();
  }
  derivatives.head(n_) = v;  // q̇
  if (!tau.allFinite() || !wrench.allFinite()) {
    // Let the Simulator report it (SimulationError naming this plant and the time).
    derivatives.tail(n_).setConstant(std::numeric_limits<double>::quiet_NaN());
    return;
  }
  // From the cached "dynamics" output (A, b, g, J at this state), which the operator's hand and
  // the controller evaluate anyway: one kinematics pass per state instead of two.
  // q̈ = A⁻¹ (Γ + Jᵀ f − b − g − D q̇), eq. (12)
  const auto& dynamics = get_dynamics_output_port().Eval(context);
  auto& scratch = context.get_mutable_scratch<WorkspaceScratch>(scratch_);
  const Eigen::VectorXd& damping = context.get_numeric_parameter(kJointDampingParameter);
  scratch.torque = tau - damping.cwiseProduct(v) - dynamics.coriolis - dynamics.gravity;
  scratch.torque.noalias() += dynamics.tool_jacobian.transpose() * wrench.tail<3>();
  scratch.mass_factor = dynamics.mass_matrix;
  const Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>> factor(scratch.mass_factor);  // in place: A = L Lᵀ
  if (factor.info() != Eigen::Success) {
    // A is not positive definite at this q (e.g. a joint that moves no mass): the Simulator
    // reports the non-finite derivative naming this plant and the time.
    derivatives.tail(n_).setConstant(std::numeric_limits<double>::quiet_NaN());
    return;
  }
  auto qdd = derivatives.tail(n_);
  qdd = scratch.torque;
  factor.solveInPlace(qdd);
}

void MultibodyPlant::CalcToolPosition(const Context& context, Eigen::VectorXd* out) const {
  auto& scratch = context.get_mutable_scratch<WorkspaceScratch>(scratch_);
  *out = model_.StationPosition(scratch.workspace(), context.get_continuous_state().head(n_),
                                model_.tool());
}

void MultibodyPlant::CalcDynamics(const Context& context, RobotDynamics* out) const {
  const auto x = context.get_continuous_state();
  auto& scratch = context.get_mutable_scratch<WorkspaceScratch>(scratch_);
  model_.ComputeDynamics(scratch.workspace(), x.head(n_), x.tail(n_), *out);
}

}  // namespace dac::multibody
