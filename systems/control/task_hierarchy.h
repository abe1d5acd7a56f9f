#pragma once
/// TaskHierarchy — prioritised operational-space control (§III.C, eq. 19–21) as a block: N TaskSpec
/// inputs in priority order → joint torque (TaskHierarchySolver).
///
///   inputs:  "dynamics"     multibody::RobotDynamics (A, b, g)
///            "task_k"       TaskSpec of level k (k = 0 highest), m_k×n, k = 0..N−1
///   outputs: "torque"       vector[n]: Γ = Σ_k J_{k|prec}ᵀ F_{k|prec}               eq. (19)
///            "diagnostics"  TaskHierarchyDiagnostics: per level active / rank /
///                                 achieved acceleration / error, and the predicted q̈
///   state:   none; both outputs are direct feedthrough of every input.
///   scratch: the solver's workspace (one per context): an evaluation allocates nothing.
///
/// The three levels IF (1) → tangent (2) → posture (n) are eq. (20); Cartesian (3) → posture (n)
/// is eq. (21). An inactive task (TaskSpec::active false) contributes nothing and leaves the
/// null space unchanged. Options (TaskHierarchyOptions): gravity / Coriolis compensation (the LWR
/// run does not compensate Coriolis), joint- or task-space compensation, the singular-value
/// threshold with which a level that has run out of DOF stays finite.
///
/// Errors: a task whose size does not match its level, non-finite entries in an active task or
/// the dynamics, or a mass matrix that is not SPD throw std::invalid_argument naming the level.

#include <vector>

#include <Eigen/Core>

#include "dac/systems/control/task_hierarchy_solver.h"
#include "dac/systems/control/task_spec.h"
#include "dac/systems/framework/leaf_system.h"
#include "dac/systems/multibody/robot_state.h"

namespace dac::control {

/// What the "diagnostics" output carries.
struct TaskHierarchyDiagnostics {
  std::vector<TaskLevelDiagnostics> levels;  ///< one per level, in priority order
  Eigen::VectorXd joint_acceleration;        ///< q̈ = A⁻¹(Γ − b̂ − ĝ) the model predicts
};

class TaskHierarchy final : public systems::LeafSystem {
 public:
  /// Throws std::invalid_argument as TaskHierarchySolver does (num_joints < 1, empty list, a
  /// dimension < 1, a bad tolerance).
  TaskHierarchy(int num_joints, std::vector<int> task_dimensions,
                TaskHierarchyOptions options = {});

  const systems::InputPortOf<multibody::RobotDynamics>& get_dynamics_input_port() const {
    return dynamics_;
  }
  /// Level k (0 = highest priority); throws std::out_of_range naming k and N.
  const systems::InputPortOf<TaskSpec>& get_task_input_port(int level) const;
  const systems::OutputPortOf<Eigen::VectorXd>& get_torque_output_port() const { return torque_; }
  const systems::OutputPortOf<TaskHierarchyDiagnostics>& get_diagnostics_output_port() const {
    return diagnostics_;
  }

  const TaskHierarchySolver& solver() const { return solver_; }
  int num_levels() const { return solver_.num_levels(); }
  int num_joints() const { return solver_.num_joints(); }

 private:
  struct Scratch {
    TaskHierarchyWorkspace workspace;
    std::vector<const TaskSpec*> tasks;
  };
  struct Solution {
    Eigen::VectorXd torque;
    TaskHierarchyDiagnostics diagnostics;
  };

  std::vector<systems::InputPortOf<TaskSpec>> DeclareTaskInputs();
  Solution MakeSolutionModel() const;

  TaskHierarchySolver solver_;
  systems::InputPortOf<multibody::RobotDynamics> dynamics_;
  std::vector<systems::InputPortOf<TaskSpec>> tasks_;
  int scratch_ = -1;
  int solution_cache_ = -1;
  systems::OutputPortOf<Eigen::VectorXd> torque_;
  systems::OutputPortOf<TaskHierarchyDiagnostics> diagnostics_;
};

}  // namespace dac::control
