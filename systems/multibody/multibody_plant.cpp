#include "dac/systems/multibody/multibody_plant.h"

#include <Eigen/Cholesky>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

#include "dac/systems/multibody/internal/joint_vector_checks.h"
#include "dac/systems/multibody/internal/workspace_scratch.h"

namespace dac::multibody {

using internal::WorkspaceScratch;
using systems::Context;
using systems::DependencyTicket;

namespace {

[[noreturn]] void Fail(const std::string& what) {
  throw std::invalid_argument("MultibodyPlant: " + what);
}

void CheckJointVector(const char* what, const Eigen::Ref<const Eigen::VectorXd>& x, int n,
                      const std::string& model_name, bool allow_empty, bool nonnegative) {
  internal::CheckJointVector("MultibodyPlant", what, x, n, model_name, allow_empty, nonnegative);
}

Eigen::VectorXd InitialState(const RobotModel& model, const MultibodyPlantOptions& options) {
  const int n = model.num_joints();
  CheckJointVector("options.initial_positions", options.initial_positions, n, model.name(), true,
                   false);
  CheckJointVector("options.initial_velocities", options.initial_velocities, n, model.name(), true,
                   false);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(2 * n);
  if (options.initial_positions.size() != 0) x.head(n) = options.initial_positions;
  if (options.initial_velocities.size() != 0) x.tail(n) = options.initial_velocities;
  return x;
}

int CheckedNumJoints(const RobotModel& model) {
  if (model.num_joints() < 1) Fail("model '" + model.name() + "' has no movable joint");
  return model.num_joints();
}

// Every output depends on the continuous state only: no direct feedthrough.
RobotSystem::OutputPrerequisites StateOnly() {
  const systems::Prerequisites xc{DependencyTicket::xc()};
  RobotSystem::OutputPrerequisites p;
  p.state = p.positions = p.velocities = p.tool_position = p.robot_state = p.dynamics = xc;
  return p;
}

}  // namespace

MultibodyPlant::MultibodyPlant(RobotModel model, const MultibodyPlantOptions& options)
    : RobotSystem(CheckedNumJoints(model), StateOnly()),
      model_(std::move(model)),
      n_(model_.num_joints()) {
  CheckJointVector("options.joint_damping", options.joint_damping, n_, model_.name(), true, true);
  DeclareContinuousState(InitialState(model_, options));
  const int parameter = DeclareNumericParameter(
      options.joint_damping.size() != 0 ? options.joint_damping : model_.joint_damping());
  if (parameter != kJointDampingParameter)
    throw std::logic_error("MultibodyPlant: parameter index");
  scratch_ = DeclareScratch(WorkspaceScratch(model_));
}

void MultibodyPlant::SetPositions(Context* context,
                                  const Eigen::Ref<const Eigen::VectorXd>& q) const {
  CheckJointVector("SetPositions: q", q, n_, model_.name(), false, false);
  GetMyMutableContextFromRoot(context).get_mutable_continuous_state().head(n_) = q;
}

void MultibodyPlant::SetVelocities(Context* context,
                                   const Eigen::Ref<const Eigen::VectorXd>& v) const {
  CheckJointVector("SetVelocities: v", v, n_, model_.name(), false, false);
  GetMyMutableContextFromRoot(context).get_mutable_continuous_state().tail(n_) = v;
}

Eigen::VectorXd MultibodyPlant::GetPositions(const Context& context) const {
  return GetMyContextFromRoot(context).get_continuous_state().head(n_);
}

Eigen::VectorXd MultibodyPlant::GetVelocities(const Context& context) const {
  return GetMyContextFromRoot(context).get_continuous_state().tail(n_);
}

void MultibodyPlant::SetJointDamping(Context* context,
                                     const Eigen::Ref<const Eigen::VectorXd>& damping) const {
  CheckJointVector("SetJointDamping: damping", damping, n_, model_.name(), false, true);
  GetMyMutableContextFromRoot(context).get_mutable_numeric_parameter(kJointDampingParameter) =
      damping;
}

const Eigen::VectorXd& MultibodyPlant::GetJointDamping(const Context& context) const {
  return GetMyContextFromRoot(context).get_numeric_parameter(kJointDampingParameter);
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

void MultibodyPlant::CalcState(const Context& context, Eigen::VectorXd* out) const {
  *out = context.get_continuous_state();
}

void MultibodyPlant::CalcPositions(const Context& context, Eigen::VectorXd* out) const {
  *out = context.get_continuous_state().head(n_);
}

void MultibodyPlant::CalcVelocities(const Context& context, Eigen::VectorXd* out) const {
  *out = context.get_continuous_state().tail(n_);
}

void MultibodyPlant::CalcToolPosition(const Context& context, Eigen::VectorXd* out) const {
  auto& scratch = context.get_mutable_scratch<WorkspaceScratch>(scratch_);
  *out = model_.StationPosition(scratch.workspace(), context.get_continuous_state().head(n_),
                                model_.tool());
}

void MultibodyPlant::CalcRobotState(const Context& context, RobotState* out) const {
  const auto x = context.get_continuous_state();
  out->q = x.head(n_);
  out->v = x.tail(n_);
}

void MultibodyPlant::CalcDynamics(const Context& context, RobotDynamics* out) const {
  const auto x = context.get_continuous_state();
  auto& scratch = context.get_mutable_scratch<WorkspaceScratch>(scratch_);
  model_.ComputeDynamics(scratch.workspace(), x.head(n_), x.tail(n_), *out);
}

}  // namespace dac::multibody
