#include "dac/systems/control/cartesian_tangent_task_law.h"

#include <cmath>
#include <stdexcept>
#include <utility>

#include <Eigen/Geometry>

#include "dac/systems/control/internal/checks.h"

namespace dac::control {

namespace {
constexpr const char* kWho = "CartesianTangentTaskLaw";
// Below this, the previous tangent is taken as parallel to the new normal and the frame reseeded.
constexpr double kReseedNorm = 1e-6;
}  // namespace

CartesianTangentTaskLaw::CartesianTangentTaskLaw(int num_joints, const Parameters& parameters)
    : n_(num_joints), parameters_(parameters) {
  internal::CheckJoints(kWho, num_joints);
  systems::CheckOptionFields(kWho, parameters);  // the ranges of VisitFields
}

TaskSpec CartesianTangentTaskLaw::MakeTaskSpec(std::string name) const {
  return TaskSpec(std::move(name), 2, n_);
}

bool CartesianTangentTaskLaw::UpdateFrame(const Eigen::Vector3d& gradient, double min_gradient_norm,
                                          TangentFrame* frame) {
  if (frame == nullptr) throw std::invalid_argument("CartesianTangentTaskLaw: frame is null");
  const double g = gradient.norm();
  if (!(g >= min_gradient_norm) || !std::isfinite(g)) return false;
  const Eigen::Vector3d n = gradient / g;
  Eigen::Vector3d t1 = Eigen::Vector3d::Zero();
  double t1_norm = 0.0;
  if (frame->valid) {
    t1 = frame->tangent1 - frame->tangent1.dot(n) * n;
    t1_norm = t1.norm();
  }
  if (t1_norm < kReseedNorm) {
    // Seed from the world axis least aligned with n.
    Eigen::Index axis = 0;
    n.cwiseAbs().minCoeff(&axis);
    const Eigen::Vector3d e = Eigen::Vector3d::Unit(axis);
    t1 = e - e.dot(n) * n;
    t1_norm = t1.norm();
  }
  frame->normal = n;
  frame->tangent1 = t1 / t1_norm;
  frame->tangent2 = n.cross(frame->tangent1);
  frame->valid = true;
  return true;
}

bool CartesianTangentTaskLaw::Compute(const constraints::FieldSample& field,
                                      const multibody::RobotDynamics& dynamics,
                                      const CartesianTarget& target, TangentFrame* frame,
                                      TaskSpec* task) const {
  internal::CheckTaskSize("CartesianTangentTaskLaw::Compute", task, 2, n_);
  internal::CheckToolKinematics("CartesianTangentTaskLaw::Compute", dynamics, n_);
  if (!UpdateFrame(field.gradient, parameters_.min_gradient_norm, frame)) {
    task->jacobian.setZero();
    task->bias_acceleration.setZero();
    task->reference_acceleration.setZero();
    task->active = false;
    return false;
  }
  const Eigen::Vector3d& n = frame->normal;
  const Eigen::Vector3d& xdot = dynamics.tool_velocity;
  const Eigen::Vector3d dgrad_dt =
      field.has_motion ? field.dgradient_dt : Eigen::Vector3d(Eigen::Vector3d::Zero());
  const Eigen::Vector3d grad_rate = field.hessian * xdot + dgrad_dt;
  const Eigen::Vector3d n_dot = (grad_rate - n.dot(grad_rate) * n) / field.gradient.norm();  // ṅ
  const double normal_speed = n.dot(xdot);
  const Eigen::Vector3d pd = target.acceleration +
                             parameters_.kp * (target.position - dynamics.tool_position) +
                             parameters_.kd * (target.velocity - xdot);
  const Eigen::Vector3d* tangents[2] = {&frame->tangent1, &frame->tangent2};
  for (int i = 0; i < 2; ++i) {
    const Eigen::Vector3d& t = *tangents[i];
    task->jacobian.row(i).noalias() = t.transpose() * dynamics.tool_jacobian;
    task->bias_acceleration(i) =
        -t.dot(n_dot) * normal_speed + t.dot(dynamics.tool_bias_acceleration);
    task->reference_acceleration(i) = t.dot(pd);
  }
  task->active = true;
  return true;
}

}  // namespace dac::control
