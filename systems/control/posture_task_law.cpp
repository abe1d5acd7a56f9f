#include "dac/systems/control/posture_task_law.h"

#include <stdexcept>
#include <string>
#include <utility>

#include "dac/systems/control/internal/checks.h"

namespace dac::control {

namespace {
constexpr const char* kWho = "PostureTaskLaw";
}

PostureTaskLaw::PostureTaskLaw(int num_joints, const Parameters& parameters)
    : n_(num_joints), parameters_(parameters) {
  internal::CheckJoints(kWho, num_joints);
  systems::CheckOptionFields(kWho, parameters);  // the ranges of VisitFields
}

TaskSpec PostureTaskLaw::MakeTaskSpec(std::string name) const {
  TaskSpec task(std::move(name), n_, n_);
  task.jacobian.setIdentity();
  return task;
}

void PostureTaskLaw::Compute(const multibody::RobotState& state,
                             const Eigen::Ref<const Eigen::VectorXd>& q_desired,
                             TaskSpec* task) const {
  internal::CheckTaskSize("PostureTaskLaw::Compute", task, n_, n_);
  if (state.q.size() != n_ || state.v.size() != n_ || q_desired.size() != n_) {
    throw std::invalid_argument(
        "PostureTaskLaw::Compute: state.q, state.v and q_desired must have size " +
        std::to_string(n_) + ", got " + std::to_string(state.q.size()) + ", " +
        std::to_string(state.v.size()) + " and " + std::to_string(q_desired.size()));
  }
  task->jacobian.setIdentity();
  task->bias_acceleration.setZero();
  task->reference_acceleration = parameters_.kp * (q_desired - state.q) - parameters_.kd * state.v;
  task->active = true;
}

}  // namespace dac::control
