#include "dac/systems/control/task_hierarchy.h"

#include <span>
#include <stdexcept>
#include <string>
#include <utility>

namespace dac::control {

using systems::Context;
using systems::DependencyTicket;

namespace {

void CopyDiagnostics(const std::vector<TaskLevelDiagnostics>& in,
                     std::vector<TaskLevelDiagnostics>* out) {
  for (size_t k = 0; k < in.size(); ++k) {
    TaskLevelDiagnostics& d = (*out)[k];
    d.active = in[k].active;
    d.rank = in[k].rank;
    d.achieved_acceleration = in[k].achieved_acceleration;  // same size: no allocation
    d.acceleration_error = in[k].acceleration_error;
  }
}

}  // namespace

std::vector<systems::InputPortOf<TaskSpec>> TaskHierarchy::DeclareTaskInputs() {
  std::vector<systems::InputPortOf<TaskSpec>> tasks;
  for (int k = 0; k < solver_.num_levels(); ++k) {
    const std::string name = "task_" + std::to_string(k);
    tasks.push_back(DeclareAbstractInputPort(
        name,
        TaskSpec(name, solver_.task_dimensions()[static_cast<size_t>(k)], solver_.num_joints())));
  }
  return tasks;
}

TaskHierarchy::Solution TaskHierarchy::MakeSolutionModel() const {
  Solution model;
  model.torque.setZero(solver_.num_joints());
  model.diagnostics.levels = solver_.MakeWorkspace().diagnostics;
  model.diagnostics.joint_acceleration.setZero(solver_.num_joints());
  return model;
}

TaskHierarchy::TaskHierarchy(int num_joints, std::vector<int> task_dimensions,
                             TaskHierarchyOptions options)
    : solver_(num_joints, std::move(task_dimensions), options),
      dynamics_(DeclareAbstractInputPort("dynamics", multibody::RobotDynamics(num_joints))),
      tasks_(DeclareTaskInputs()),
      scratch_(DeclareScratch(Scratch{
          solver_.MakeWorkspace(),
          std::vector<const TaskSpec*>(static_cast<size_t>(solver_.num_levels()), nullptr)})),
      solution_cache_(DeclareCacheEntry(
          "solution", MakeSolutionModel(),
          [this](const Context& context, Solution* out) {
            Scratch& s = context.get_mutable_scratch<Scratch>(scratch_);
            for (size_t k = 0; k < tasks_.size(); ++k) s.tasks[k] = &tasks_[k].Eval(context);
            // eq. (19): Γ = Σ J_{k|prec}ᵀ F_{k|prec}
            solver_.Solve(dynamics_.Eval(context),
                          std::span<const TaskSpec* const>(s.tasks.data(), s.tasks.size()),
                          &s.workspace);
            out->torque = s.workspace.torque;
            out->diagnostics.joint_acceleration = s.workspace.joint_acceleration;
            CopyDiagnostics(s.workspace.diagnostics, &out->diagnostics.levels);
          },
          {DependencyTicket::all_inputs()})),
      torque_(DeclareVectorOutputPort("torque", num_joints,
                                      [this](const Context& context, Eigen::VectorXd* out) {
                                        *out = EvalCache<Solution>(context, solution_cache_).torque;
                                      },
                                      {DependencyTicket::cache_entry(solution_cache_)})),
      diagnostics_(DeclareAbstractOutputPort<TaskHierarchyDiagnostics>(
          "diagnostics", MakeSolutionModel().diagnostics,
          [this](const Context& context, TaskHierarchyDiagnostics* out) {
            const TaskHierarchyDiagnostics& in =
                EvalCache<Solution>(context, solution_cache_).diagnostics;
            out->joint_acceleration = in.joint_acceleration;
            CopyDiagnostics(in.levels, &out->levels);
          },
          {DependencyTicket::cache_entry(solution_cache_)})) {}

const systems::InputPortOf<TaskSpec>& TaskHierarchy::get_task_input_port(int level) const {
  if (level < 0 || level >= num_levels()) {
    throw std::out_of_range("TaskHierarchy '" + get_name() + "': no task level " +
                            std::to_string(level) + " (the hierarchy has " +
                            std::to_string(num_levels()) + " levels)");
  }
  return tasks_[static_cast<size_t>(level)];
}

}  // namespace dac::control
