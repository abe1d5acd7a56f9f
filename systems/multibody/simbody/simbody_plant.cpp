#include "dac/systems/multibody/simbody/simbody_plant.h"

#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>

namespace dac::simbody {

using multibody::RobotDynamics;
using multibody::RobotModel;
using multibody::RobotWorkspace;
using multibody::Vector6d;
using systems::Context;

namespace {

[[noreturn]] void Fail(const std::string& what) {
  throw std::invalid_argument("SimbodyPlant: " + what);
}

SimbodyModel MakeSimbodyModel(RobotModel model, const SimbodyPlantOptions& options) {
  if (options.gravity && !options.gravity->allFinite()) Fail("options.gravity is not finite");
  SimbodyModelOptions simbody_options;
  simbody_options.gravity = options.gravity;
  return SimbodyModel(std::move(model), simbody_options);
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
    : SimulatedRobot("SimbodyPlant", model, options.initial_positions, options.initial_velocities,
                     options.joint_damping),
      simbody_model_(MakeSimbodyModel(std::move(model), options)),
      dynamics_model_(options.dynamics_model),
      n_(num_joints()) {
  const RobotModel& m = simbody_model_.robot_model();
  if (dynamics_model_ && dynamics_model_->num_joints() != n_) {
    Fail("options.dynamics_model '" + dynamics_model_->name() + "' has " +
         std::to_string(dynamics_model_->num_joints()) + " joints, model '" + m.name() + "' has " +
         std::to_string(n_));
  }
  scratch_ = DeclareScratch(PlantScratch(simbody_model_, dynamics_model_));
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

void SimbodyPlant::CalcToolPosition(const Context& context, Eigen::VectorXd* out) const {
  auto& scratch = context.get_mutable_scratch<PlantScratch>(scratch_);
  *out = simbody_model_.StationPosition(scratch.workspace(),
                                        context.get_continuous_state().head(n_), model().tool());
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
