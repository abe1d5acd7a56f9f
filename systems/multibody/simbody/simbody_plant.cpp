#include "dac/systems/multibody/simbody/simbody_plant.h"

#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include "dac/systems/multibody/internal/joint_vector_checks.h"

namespace dac::simbody {

using multibody::RobotDynamics;
using multibody::RobotModel;
using multibody::RobotState;
using multibody::RobotSystem;
using multibody::RobotWorkspace;
using multibody::Vector6d;
using systems::Context;
using systems::DependencyTicket;

namespace {

[[noreturn]] void Fail(const std::string& what) {
  throw std::invalid_argument("SimbodyPlant: " + what);
}

void CheckJointVector(const char* what, const Eigen::Ref<const Eigen::VectorXd>& x, int n,
                      const std::string& model_name, bool allow_empty, bool nonnegative) {
  multibody::internal::CheckJointVector("SimbodyPlant", what, x, n, model_name, allow_empty,
                                        nonnegative);
}

int CheckedNumJoints(const RobotModel& model) {
  if (model.num_joints() < 1) Fail("model '" + model.name() + "' has no movable joint");
  return model.num_joints();
}

SimbodyModel MakeSimbodyModel(RobotModel model, const SimbodyPlantOptions& options) {
  if (options.gravity && !options.gravity->allFinite()) Fail("options.gravity is not finite");
  SimbodyModelOptions simbody_options;
  simbody_options.gravity = options.gravity;
  return SimbodyModel(std::move(model), simbody_options);
}

Eigen::VectorXd InitialState(const RobotModel& model, const SimbodyPlantOptions& options) {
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

// Every output depends on the continuous state only: no direct feedthrough.
RobotSystem::OutputPrerequisites StateOnly() {
  const systems::Prerequisites xc{DependencyTicket::xc()};
  RobotSystem::OutputPrerequisites p;
  p.state = p.positions = p.velocities = p.tool_position = p.robot_state = p.dynamics = xc;
  return p;
}

// The per-context buffers: a Simbody workspace (and one of the dynamics model, if any). A copy
// (made once per context and on Context::Clone) makes fresh workspaces for the same models, so
// contexts never share a SimTK::State; assignment keeps the target's own.
class PlantScratch {
 public:
  PlantScratch(const SimbodyModel& model, const std::optional<RobotModel>& dynamics_model)
      : model_(model),
        dynamics_model_(dynamics_model),
        workspace_(std::make_unique<SimbodyWorkspace>(model.MakeWorkspace())),
        qdd(Eigen::VectorXd::Zero(model.num_joints())) {
    if (dynamics_model_) {
      dynamics_workspace_ = std::make_unique<RobotWorkspace>(dynamics_model_->MakeWorkspace());
    }
  }
  PlantScratch(const PlantScratch& other) : PlantScratch(other.model_, other.dynamics_model_) {}
  PlantScratch& operator=(const PlantScratch& /*other*/) { return *this; }
  PlantScratch(PlantScratch&&) noexcept = default;
  PlantScratch& operator=(PlantScratch&&) noexcept = default;
  ~PlantScratch() = default;

  SimbodyWorkspace& workspace() { return *workspace_; }
  RobotWorkspace& dynamics_workspace() { return *dynamics_workspace_; }

 private:
  SimbodyModel model_;
  std::optional<RobotModel> dynamics_model_;
  std::unique_ptr<SimbodyWorkspace> workspace_;
  std::unique_ptr<RobotWorkspace> dynamics_workspace_;

 public:
  Eigen::VectorXd qdd;  ///< n: ForwardDynamics' output before it goes into the derivative
};

}  // namespace

SimbodyPlant::SimbodyPlant(RobotModel model, const SimbodyPlantOptions& options)
    : RobotSystem(CheckedNumJoints(model), StateOnly()),
      simbody_model_(MakeSimbodyModel(model, options)),
      dynamics_model_(options.dynamics_model),
      n_(model.num_joints()) {
  const RobotModel& m = simbody_model_.robot_model();
  CheckJointVector("options.joint_damping", options.joint_damping, n_, m.name(), true, true);
  if (dynamics_model_ && dynamics_model_->num_joints() != n_) {
    Fail("options.dynamics_model '" + dynamics_model_->name() + "' has " +
         std::to_string(dynamics_model_->num_joints()) + " joints, model '" + m.name() + "' has " +
         std::to_string(n_));
  }
  DeclareContinuousState(InitialState(m, options));
  const int parameter = DeclareNumericParameter(
      options.joint_damping.size() != 0 ? options.joint_damping : m.joint_damping());
  if (parameter != kJointDampingParameter) throw std::logic_error("SimbodyPlant: parameter index");
  scratch_ = DeclareScratch(PlantScratch(simbody_model_, dynamics_model_));
}

void SimbodyPlant::SetPositions(Context* context,
                                const Eigen::Ref<const Eigen::VectorXd>& q) const {
  CheckJointVector("SetPositions: q", q, n_, model().name(), false, false);
  GetMyMutableContextFromRoot(context).get_mutable_continuous_state().head(n_) = q;
}

void SimbodyPlant::SetVelocities(Context* context,
                                 const Eigen::Ref<const Eigen::VectorXd>& v) const {
  CheckJointVector("SetVelocities: v", v, n_, model().name(), false, false);
  GetMyMutableContextFromRoot(context).get_mutable_continuous_state().tail(n_) = v;
}

Eigen::VectorXd SimbodyPlant::GetPositions(const Context& context) const {
  return GetMyContextFromRoot(context).get_continuous_state().head(n_);
}

Eigen::VectorXd SimbodyPlant::GetVelocities(const Context& context) const {
  return GetMyContextFromRoot(context).get_continuous_state().tail(n_);
}

void SimbodyPlant::SetJointDamping(Context* context,
                                   const Eigen::Ref<const Eigen::VectorXd>& damping) const {
  CheckJointVector("SetJointDamping: damping", damping, n_, model().name(), false, true);
  GetMyMutableContextFromRoot(context).get_mutable_numeric_parameter(kJointDampingParameter) =
      damping;
}

const Eigen::VectorXd& SimbodyPlant::GetJointDamping(const Context& context) const {
  return GetMyContextFromRoot(context).get_numeric_parameter(kJointDampingParameter);
}

double SimbodyPlant::CalcKineticEnergy(const Context& root_or_own) const {
  const Context& context = GetMyContextFromRoot(root_or_own);
  const auto x = context.get_continuous_state();
  auto& scratch = context.get_mutable_scratch<PlantScratch>(scratch_);
  return simbody_model_.KineticEnergy(scratch.workspace(), x.head(n_), x.tail(n_));
}

double SimbodyPlant::CalcPotentialEnergy(const Context& root_or_own) const {
  const Context& context = GetMyContextFromRoot(root_or_own);
  auto& scratch = context.get_mutable_scratch<PlantScratch>(scratch_);
  return simbody_model_.PotentialEnergy(scratch.workspace(),
                                        context.get_continuous_state().head(n_));
}

void SimbodyPlant::DoCalcTimeDerivatives(const Context& context,
                                         Eigen::Ref<Eigen::VectorXd> derivatives) const {
  const auto x = context.get_continuous_state();
  const auto q = x.head(n_);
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
  // q̈ from Simbody's forward dynamics of A q̈ + b + g = Γ + Jᵀ f − D q̇, eq. (12).
  auto& scratch = context.get_mutable_scratch<PlantScratch>(scratch_);
  const Eigen::VectorXd& damping = context.get_numeric_parameter(kJointDampingParameter);
  simbody_model_.ForwardDynamics(scratch.workspace(), q, v, tau, damping, wrench, scratch.qdd);
  derivatives.tail(n_) = scratch.qdd;
}

void SimbodyPlant::CalcState(const Context& context, Eigen::VectorXd* out) const {
  *out = context.get_continuous_state();
}

void SimbodyPlant::CalcPositions(const Context& context, Eigen::VectorXd* out) const {
  *out = context.get_continuous_state().head(n_);
}

void SimbodyPlant::CalcVelocities(const Context& context, Eigen::VectorXd* out) const {
  *out = context.get_continuous_state().tail(n_);
}

void SimbodyPlant::CalcToolPosition(const Context& context, Eigen::VectorXd* out) const {
  auto& scratch = context.get_mutable_scratch<PlantScratch>(scratch_);
  *out = simbody_model_.StationPosition(scratch.workspace(),
                                        context.get_continuous_state().head(n_), model().tool());
}

void SimbodyPlant::CalcRobotState(const Context& context, RobotState* out) const {
  const auto x = context.get_continuous_state();
  out->q = x.head(n_);
  out->v = x.tail(n_);
}

void SimbodyPlant::CalcDynamics(const Context& context, RobotDynamics* out) const {
  const auto x = context.get_continuous_state();
  auto& scratch = context.get_mutable_scratch<PlantScratch>(scratch_);
  if (dynamics_model_) {
    dynamics_model_->ComputeDynamics(scratch.dynamics_workspace(), x.head(n_), x.tail(n_), *out);
  } else {
    simbody_model_.ComputeDynamics(scratch.workspace(), x.head(n_), x.tail(n_), *out);
  }
}

}  // namespace dac::simbody
