#include "dac/systems/control/cartesian_task_law.h"

#include <stdexcept>
#include <utility>

#include "dac/systems/control/internal/checks.h"

namespace dac::control {

namespace {
constexpr const char* kWho = "CartesianTaskLaw";
}

CartesianTaskLaw::CartesianTaskLaw(int num_joints, const Parameters& parameters)
    : n_(num_joints), dimension_(0), parameters_(parameters) {
  internal::CheckJoints(kWho, num_joints);
  systems::CheckOptionFields(kWho, parameters);  // the ranges of VisitFields
  for (bool a : parameters.axes) dimension_ += a ? 1 : 0;
  if (dimension_ == 0) {
    throw std::invalid_argument("CartesianTaskLaw: parameters.axes selects no axis");
  }
}

TaskSpec CartesianTaskLaw::MakeTaskSpec(std::string name) const {
  return TaskSpec(std::move(name), dimension_, n_);
}

void CartesianTaskLaw::Compute(const multibody::RobotDynamics& dynamics,
                               const CartesianTarget& target, TaskSpec* task) const {
  internal::CheckTaskSize("CartesianTaskLaw::Compute", task, dimension_, n_);
  internal::CheckToolKinematics("CartesianTaskLaw::Compute", dynamics, n_);
  const Eigen::Vector3d reference = target.acceleration +
                                    parameters_.kp * (target.position - dynamics.tool_position) +
                                    parameters_.kd * (target.velocity - dynamics.tool_velocity);
  int row = 0;
  for (int axis = 0; axis < 3; ++axis) {
    if (!parameters_.axes[static_cast<std::size_t>(axis)]) continue;
    task->jacobian.row(row) = dynamics.tool_jacobian.row(axis);
    task->bias_acceleration(row) = dynamics.tool_bias_acceleration(axis);
    task->reference_acceleration(row) = reference(axis);
    ++row;
  }
  task->active = true;
}

}  // namespace dac::control
