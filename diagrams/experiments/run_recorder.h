#pragma once
/// RunRecorder — the experiments' measuring instrument: samples the signals an experiment diagram
/// exports (diagrams/experiment_ports.h) into a RunLog, and records every mode switch at the
/// instant it happens.
///
///   inputs:  "tool_position"    vector[3]   tool (end-effector) point (m)
///            "target_position"  vector[3]   commanded tool position (planar: x task target;
///                                           LWR: the operator's hand)
///            "user_force"       vector[3]   force of the hand on the tool (N)
///            "engaged"          vector[1]   1 when the constraint task is on
///            "level_set"        vector[1]   f at the tool point, as the controller sees it
///            "torque"           vector[n]   joint torque applied to the robot (N m)
///            "true_field"       ImplicitField over the phantom's TRUE surface points
///            "robot_state"      RobotState
///            "last_switch"      vector[3]   [count, t, f] of the controller's last mode switch
///                                           (HandsOnController); count 0 if none
///   outputs: none
///   scratch: the RunLog, the list of mode switches
///
///   periodic publish (every log_period from 0): one row
///     t, level_set, clearance, ee_x, ee_y, ee_z, ee_x_des, user_force, engaged, tau_1…tau_n,
///     level_set_true, q_1…q_n
///     , signed_clearance
///   with clearance = ‖x_tool − nearest true surface point p‖ (ImplicitField::NearestDistance),
///   level_set_true = f of the true field at the tool point, and signed_clearance = clearance
///   with the sign of (x_tool − p)·n, n the surface normal given at construction (the
///   experiment's surface_normal): negative once the tool is through the true surface; NaN
///   when n is zero (unknown). Both are constraints::MeasureClearance, what the ClearanceSensor
///   block outputs.
///   per-step publish (with_switch_record): a ModeSwitchEvent when the controller's switch count
///   grew, with the time and level it stored at the switch (the witness-located instant).
///   Without a switch record (the planar runs: `engaged` is the IF task's activity), the periodic
///   publish records a change of `engaged` at the sample time instead — no per-step evaluation,
///   which would rebuild a moving field at every integrator step.
///
/// Only measurement: what it computes never feeds back into the diagram.

#include <vector>

#include "dac/diagrams/experiments/run_log.h"
#include "dac/diagrams/experiments/run_summary.h"
#include "dac/systems/constraints/implicit_field.h"
#include "dac/systems/framework/leaf_system.h"
#include "dac/systems/multibody/robot_state.h"

namespace dac::experiments {

class RunRecorder final : public systems::LeafSystem {
 public:
  RunRecorder(int num_joints, double log_period, bool with_switch_record,
              const Eigen::Vector3d& surface_normal = Eigen::Vector3d::Zero());

  const RunLog& GetLog(const systems::Context& context) const;
  const std::vector<ModeSwitchEvent>& GetSwitches(const systems::Context& context) const;
  int num_joints() const { return n_; }

  using VectorInput = systems::InputPortOf<Eigen::VectorXd>;
  const VectorInput& get_tool_position_input_port() const { return tool_position_; }
  const VectorInput& get_target_position_input_port() const { return target_position_; }
  const VectorInput& get_user_force_input_port() const { return user_force_; }
  const VectorInput& get_engaged_input_port() const { return engaged_; }
  const VectorInput& get_level_set_input_port() const { return level_set_; }
  const VectorInput& get_torque_input_port() const { return torque_; }
  const systems::InputPortOf<constraints::ImplicitField>& get_true_field_input_port() const {
    return true_field_;
  }
  const systems::InputPortOf<multibody::RobotState>& get_robot_state_input_port() const {
    return robot_state_;
  }
  const VectorInput& get_last_switch_input_port() const { return last_switch_; }

 private:
  struct Record {
    RunLog log;
    std::vector<double> row;
    std::vector<ModeSwitchEvent> switches;
    double last_engaged = -1.0;
    long switches_counted = 0;  // the controller's count at the last switch recorded
  };
  void Sample(const systems::Context& context) const;
  void WatchMode(const systems::Context& context) const;
  void WatchEngaged(const systems::Context& context) const;
  Record& Mutable(const systems::Context& context) const;

  int n_;
  Eigen::Vector3d normal_;  // unit, or zero
  VectorInput tool_position_;
  VectorInput target_position_;
  VectorInput user_force_;
  VectorInput engaged_;
  VectorInput level_set_;
  VectorInput torque_;
  systems::InputPortOf<constraints::ImplicitField> true_field_;
  systems::InputPortOf<multibody::RobotState> robot_state_;
  VectorInput last_switch_;
  int scratch_ = -1;
};

}  // namespace dac::experiments
