#include "dac/diagrams/experiments/run_recorder.h"

#include <cmath>
#include <stdexcept>

#include "dac/systems/constraints/clearance_sensor.h"

namespace dac::experiments {

namespace {
std::vector<std::string> Columns(int n) {
  std::vector<std::string> names = RunLogColumns(n);
  names.push_back("level_set_true");
  for (int i = 1; i <= n; ++i) names.push_back("q_" + std::to_string(i));
  names.push_back("signed_clearance");
  return names;
}

int CheckedNumJoints(int num_joints, double log_period) {
  if (num_joints < 1) {
    throw std::invalid_argument("RunRecorder: num_joints must be >= 1, got " +
                                std::to_string(num_joints));
  }
  if (!(log_period > 0.0) || !std::isfinite(log_period)) {
    throw std::invalid_argument("RunRecorder: log_period must be > 0, got " +
                                std::to_string(log_period));
  }
  return num_joints;
}
}  // namespace

RunRecorder::RunRecorder(int num_joints, double log_period, bool with_switch_record,
                         const Eigen::Vector3d& surface_normal)
    : n_(CheckedNumJoints(num_joints, log_period)),
      normal_(constraints::UnitNormalOrZero(surface_normal)),
      tool_position_(DeclareVectorInputPort("tool_position", 3)),
      target_position_(DeclareVectorInputPort("target_position", 3)),
      user_force_(DeclareVectorInputPort("user_force", 3)),
      engaged_(DeclareVectorInputPort("engaged", 1)),
      level_set_(DeclareVectorInputPort("level_set", 1)),
      torque_(DeclareVectorInputPort("torque", n_)),
      true_field_(DeclareAbstractInputPort<constraints::ImplicitField>(
          "true_field", constraints::ImplicitField())),
      robot_state_(
          DeclareAbstractInputPort<multibody::RobotState>("robot_state", multibody::RobotState{})),
      last_switch_(DeclareVectorInputPort("last_switch", 3)) {
  Record model;
  model.log = RunLog(Columns(n_));
  model.row.assign(static_cast<std::size_t>(model.log.num_columns()), 0.0);
  scratch_ = DeclareScratch(model);
  DeclarePeriodicPublishEvent(log_period, 0.0,
                              [this, with_switch_record](const systems::Context& c) {
                                if (!with_switch_record) WatchEngaged(c);
                                Sample(c);
                              });
  if (with_switch_record) {
    DeclarePerStepPublishEvent([this](const systems::Context& c) { WatchMode(c); });
  }
}

RunRecorder::Record& RunRecorder::Mutable(const systems::Context& context) const {
  return GetMyContextFromRoot(context).get_mutable_scratch<Record>(scratch_);
}

const RunLog& RunRecorder::GetLog(const systems::Context& context) const {
  return Mutable(context).log;
}

const std::vector<ModeSwitchEvent>& RunRecorder::GetSwitches(
    const systems::Context& context) const {
  return Mutable(context).switches;
}

void RunRecorder::WatchMode(const systems::Context& context) const {
  Record& r = Mutable(context);
  const Eigen::VectorXd& last = last_switch_.Eval(context);
  const auto count = static_cast<long>(last[0]);
  if (count > r.switches_counted) {
    const double engaged = engaged_.Eval(context)[0];
    r.switches.push_back({last[1], engaged > 0.5, last[2]});  // as the controller stored it
    r.switches_counted = count;
  }
}

void RunRecorder::WatchEngaged(const systems::Context& context) const {
  Record& r = Mutable(context);
  const double engaged = engaged_.Eval(context)[0];
  if (r.last_engaged >= 0.0 && (engaged > 0.5) != (r.last_engaged > 0.5)) {
    r.switches.push_back({context.get_time(), engaged > 0.5, level_set_.Eval(context)[0]});
  }
  r.last_engaged = engaged;
}

void RunRecorder::Sample(const systems::Context& context) const {
  Record& r = Mutable(context);
  const Eigen::VectorXd& x = tool_position_.Eval(context);
  const Eigen::VectorXd& target = target_position_.Eval(context);
  const Eigen::VectorXd& force = user_force_.Eval(context);
  const Eigen::VectorXd& torque = torque_.Eval(context);
  const constraints::ImplicitField& truth = true_field_.Eval(context);
  const multibody::RobotState& state = robot_state_.Eval(context);
  const Eigen::Vector3d tool = x.head<3>();
  std::size_t k = 0;
  auto put = [&](double v) { r.row[k++] = v; };
  put(context.get_time());
  put(level_set_.Eval(context)[0]);
  const constraints::Clearance clearance = constraints::MeasureClearance(truth, tool, normal_);
  put(clearance.distance);
  put(tool.x());
  put(tool.y());
  put(tool.z());
  put(target[0]);
  put(force.norm());
  put(engaged_.Eval(context)[0] > 0.5 ? 1.0 : 0.0);
  for (int i = 0; i < n_; ++i) put(torque[i]);
  put(truth.Value(tool));
  for (int i = 0; i < n_; ++i) put(state.q.size() == n_ ? state.q[i] : std::nan(""));
  put(clearance.signed_distance);
  r.log.Append(r.row);
}

}  // namespace dac::experiments
