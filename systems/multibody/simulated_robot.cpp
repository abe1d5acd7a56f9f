#include "dac/systems/multibody/simulated_robot.h"

#include <stdexcept>
#include <utility>

#include "dac/systems/multibody/internal/joint_vector_checks.h"

namespace dac::multibody {

using systems::Context;
using systems::DependencyTicket;

namespace {

int CheckedNumJoints(const std::string& block, const RobotModel& model) {
  if (model.num_joints() < 1) {
    throw std::invalid_argument(block + ": model '" + model.name() + "' has no movable joint");
  }
  return model.num_joints();
}

}  // namespace

SimulatedRobot::SimulatedRobot(std::string block, const RobotModel& model,
                               const Eigen::VectorXd& initial_positions,
                               const Eigen::VectorXd& initial_velocities,
                               const Eigen::VectorXd& joint_damping)
    : RobotSystem(CheckedNumJoints(block, model), StateOnlyPrerequisites()),
      block_(std::move(block)),
      model_name_(model.name()) {
  const int n = num_joints();
  CheckJointVector("options.joint_damping", joint_damping, true, true);
  CheckJointVector("options.initial_positions", initial_positions, true, false);
  CheckJointVector("options.initial_velocities", initial_velocities, true, false);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(2 * n);
  if (initial_positions.size() != 0) x.head(n) = initial_positions;
  if (initial_velocities.size() != 0) x.tail(n) = initial_velocities;
  DeclareContinuousState(x);
  const int parameter =
      DeclareNumericParameter(joint_damping.size() != 0 ? joint_damping : model.joint_damping());
  if (parameter != kJointDampingParameter) throw std::logic_error(block_ + ": parameter index");
}

RobotSystem::OutputPrerequisites SimulatedRobot::StateOnlyPrerequisites() {
  const systems::Prerequisites xc{DependencyTicket::xc()};
  OutputPrerequisites p;
  p.state = p.positions = p.velocities = p.tool_position = p.robot_state = p.dynamics = xc;
  return p;
}

void SimulatedRobot::CheckJointVector(const char* what, const Eigen::Ref<const Eigen::VectorXd>& x,
                                      bool allow_empty, bool nonnegative) const {
  internal::CheckJointVector(block_.c_str(), what, x, num_joints(), model_name_, allow_empty,
                             nonnegative);
}

void SimulatedRobot::Fail(const std::string& what) const {
  throw std::invalid_argument(block_ + ": " + what);
}

void SimulatedRobot::SetPositions(Context* context,
                                  const Eigen::Ref<const Eigen::VectorXd>& q) const {
  CheckJointVector("SetPositions: q", q, false, false);
  GetMyMutableContextFromRoot(context).get_mutable_continuous_state().head(num_joints()) = q;
}

void SimulatedRobot::SetVelocities(Context* context,
                                   const Eigen::Ref<const Eigen::VectorXd>& v) const {
  CheckJointVector("SetVelocities: v", v, false, false);
  GetMyMutableContextFromRoot(context).get_mutable_continuous_state().tail(num_joints()) = v;
}

Eigen::VectorXd SimulatedRobot::GetPositions(const Context& context) const {
  return GetMyContextFromRoot(context).get_continuous_state().head(num_joints());
}

Eigen::VectorXd SimulatedRobot::GetVelocities(const Context& context) const {
  return GetMyContextFromRoot(context).get_continuous_state().tail(num_joints());
}

void SimulatedRobot::SetJointDamping(Context* context,
                                     const Eigen::Ref<const Eigen::VectorXd>& damping) const {
  CheckJointVector("SetJointDamping: damping", damping, false, true);
  GetMyMutableContextFromRoot(context).get_mutable_numeric_parameter(kJointDampingParameter) =
      damping;
}

const Eigen::VectorXd& SimulatedRobot::GetJointDamping(const Context& context) const {
  return GetMyContextFromRoot(context).get_numeric_parameter(kJointDampingParameter);
}

void SimulatedRobot::CalcState(const Context& context, Eigen::VectorXd* out) const {
  *out = context.get_continuous_state();
}

void SimulatedRobot::CalcPositions(const Context& context, Eigen::VectorXd* out) const {
  *out = context.get_continuous_state().head(num_joints());
}

void SimulatedRobot::CalcVelocities(const Context& context, Eigen::VectorXd* out) const {
  *out = context.get_continuous_state().tail(num_joints());
}

void SimulatedRobot::CalcRobotState(const Context& context, RobotState* out) const {
  const auto x = context.get_continuous_state();
  out->q = x.head(num_joints());
  out->v = x.tail(num_joints());
}

}  // namespace dac::multibody
