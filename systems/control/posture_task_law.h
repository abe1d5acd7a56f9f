#pragma once
/// PostureTaskLaw — the joint-space posture task J_p of eq. (20)/(21), in the DOF the tasks
/// above it leave free.
///
///   inputs:  RobotState (q, q̇), q_des
///   output:  TaskSpec, n×n:  J_p = I,  J̇_p q̇ = 0
///   ẍ_ref = Kp (q_des − q) − Kd q̇        (Kp = 0: pure damping, as on the LWR, §IV.B)

#include <string>

#include <Eigen/Core>

#include "dac/systems/control/task_spec.h"
#include "dac/systems/framework/option_fields.h"
#include "dac/systems/multibody/robot_state.h"

namespace dac::control {

class PostureTaskLaw {
 public:
  struct Parameters {
    double kp = 0.0;  ///< 1/s², 0: pure damping
    double kd = 0.0;  ///< 1/s
  };

  /// Throws std::invalid_argument if num_joints < 1 or a gain is negative or not finite.
  PostureTaskLaw(int num_joints, const Parameters& parameters);

  TaskSpec MakeTaskSpec(std::string name = "posture") const;  ///< n×n, J = I

  /// Writes the task (active = true). Allocates nothing. Throws std::invalid_argument on sizes.
  void Compute(const multibody::RobotState& state,
               const Eigen::Ref<const Eigen::VectorXd>& q_desired, TaskSpec* task) const;

  int num_joints() const { return n_; }
  const Parameters& parameters() const { return parameters_; }

 private:
  int n_;
  Parameters parameters_;
};

/// The fields of PostureTaskLaw::Parameters and their ranges (option_fields.h).
template <class V>
void VisitFields(V& v, PostureTaskLaw::Parameters& p) {
  v.Number("kp", p.kp, systems::Limits::NonNegative());
  v.Number("kd", p.kd, systems::Limits::NonNegative());
}

}  // namespace dac::control
