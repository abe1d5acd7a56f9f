#include "dac/systems/control/implicit_function_task_law.h"

#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#include "dac/systems/control/internal/checks.h"

namespace dac::control {

namespace {
constexpr const char* kWho = "ImplicitFunctionTaskLaw";
}

ImplicitFunctionTaskLaw::ImplicitFunctionTaskLaw(int num_joints, const Parameters& parameters)
    : n_(num_joints), parameters_(parameters) {
  internal::CheckJoints(kWho, num_joints);
  systems::CheckOptionFields(kWho, parameters);  // the ranges of VisitFields
}

TaskSpec ImplicitFunctionTaskLaw::MakeTaskSpec(std::string name) const {
  return TaskSpec(std::move(name), 1, n_);
}

ImplicitFunctionTaskState ImplicitFunctionTaskLaw::Compute(
    const constraints::FieldSample& field, const multibody::RobotDynamics& dynamics, TaskSpec* task,
    const Eigen::Matrix<double, 3, Eigen::Dynamic>* tool_jacobian_derivative) const {
  internal::CheckTaskSize("ImplicitFunctionTaskLaw::Compute", task, 1, n_);
  internal::CheckToolKinematics("ImplicitFunctionTaskLaw::Compute", dynamics, n_);
  if (tool_jacobian_derivative != nullptr && tool_jacobian_derivative->cols() != n_) {
    throw std::invalid_argument("ImplicitFunctionTaskLaw::Compute: tool_jacobian_derivative is 3x" +
                                std::to_string(tool_jacobian_derivative->cols()) +
                                ", the law is sized for " + std::to_string(n_) + " joints");
  }

  ImplicitFunctionTaskState state;
  state.level = field.f;
  const Eigen::Matrix<double, 3, Eigen::Dynamic>& jac = dynamics.tool_jacobian;
  const Eigen::Vector3d& grad = field.gradient;
  const Eigen::Vector3d& xdot = dynamics.tool_velocity;

  // a = J_f J (row, eq. 8), stored unnormalised in the task first.
  auto row = task->jacobian.row(0);
  row.noalias() = grad.transpose() * jac;
  const double s = row.norm();
  if (!(s >= parameters_.min_jacobian_norm) || !std::isfinite(s) || !std::isfinite(field.f)) {
    task->jacobian.setZero();
    task->bias_acceleration.setZero();
    task->reference_acceleration.setZero();
    task->active = false;
    return state;
  }

  // J Jᵀ∇f = J aᵀ and, with J̇, J̇ Jᵀ∇f = J̇ aᵀ (3-vectors: no allocation).
  const Eigen::Vector3d j_at = jac * row.transpose();
  const bool motion = field.has_motion;
  const double df_dt = motion ? field.df_dt : 0.0;
  const Eigen::Vector3d dgrad_dt =
      motion ? field.dgradient_dt : Eigen::Vector3d(Eigen::Vector3d::Zero());
  const double d2f_dt2 = motion ? field.d2f_dt2 : 0.0;

  const Eigen::Vector3d grad_rate = field.hessian * xdot + dgrad_dt;  // d∇f/dt along the motion
  double a_adot = j_at.dot(grad_rate);                                // a·ȧ, field part
  if (tool_jacobian_derivative != nullptr) {
    const Eigen::Vector3d jdot_at = (*tool_jacobian_derivative) * row.transpose();
    a_adot += grad.dot(jdot_at);  // a·(∇fᵀ J̇)ᵀ
  }
  const double s_dot = a_adot / s;

  row /= s;                                // J_IF, eq. (9)
  const double x_if = grad.dot(xdot) / s;  // ẋ_IF, eq. (10)
  const double adot_qdot = xdot.dot(field.hessian * xdot) + dgrad_dt.dot(xdot) +
                           grad.dot(dynamics.tool_bias_acceleration);  // ȧ q̇
  const double bias = adot_qdot / s - x_if * s_dot / s;                // J̇_IF q̇
  const double x_des = -df_dt / s;                                     // eq. (11)
  const double df_dt_rate = d2f_dt2 + dgrad_dt.dot(xdot);  // d(∂f/∂t)/dt along the motion
  const double xdd_des = -df_dt_rate / s + df_dt * s_dot / (s * s);  // eq. (16)

  const Parameters& p = parameters_;
  const bool feed_forward = motion && p.use_feed_forward;
  const double e = p.normalize_level ? field.f / s : field.f;  // the task's position error
  const double xdd_ref = feed_forward ? xdd_des - p.kp * e + p.kd * (x_des - x_if)  // eq. (15)
                                      : -p.kp * e - p.kd * x_if;                    // eq. (17)

  task->bias_acceleration(0) = bias;
  task->reference_acceleration(0) = xdd_ref;
  task->active = true;

  state.active = true;
  state.feed_forward = feed_forward;
  state.jacobian_norm = s;
  state.jacobian_norm_rate = s_dot;
  state.velocity = x_if;
  state.desired_velocity = x_des;
  state.desired_acceleration = xdd_des;
  state.bias_acceleration = bias;
  state.reference_acceleration = xdd_ref;
  return state;
}

}  // namespace dac::control
