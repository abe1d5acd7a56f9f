/// The control blocks from Python: the HandsOnController (the paper's §III controller, a diagram
/// of its task laws and hierarchy) with its options, and the blocks it is made of, to build one's
/// own controller: the field at the tool (FieldAtToolSampler), the tasks (ImplicitFunctionTask,
/// eq. 9–17; CartesianTask, CartesianTangentTask, PostureTask, eq. 20–21), the TaskHierarchy
/// (eq. 18–21) and the operator's hand. Each block's parameters are a dict of the keys its
/// VisitFields declares (internal/options.h), as in a --config file's section.

#include <vector>

#include "dac/systems/control/cartesian_tangent_task.h"
#include "dac/systems/control/cartesian_task.h"
#include "dac/systems/control/field_at_tool_sampler.h"
#include "dac/systems/control/hands_on_controller.h"
#include "dac/systems/control/implicit_function_task.h"
#include "dac/systems/control/operator_hand.h"
#include "dac/systems/control/posture_task.h"
#include "dac/systems/control/task_hierarchy.h"
#include "internal/bindings.h"
#include "internal/options.h"

namespace dac::python {

using control::HandsOnController;
using control::HandsOnControllerOptions;
using systems::InputPort;
using systems::OutputPort;

namespace {

using control::CartesianTangentTask;
using control::CartesianTangentTaskLaw;
using control::CartesianTask;
using control::CartesianTaskLaw;
using control::FieldAtToolSampler;
using control::ImplicitFunctionTask;
using control::ImplicitFunctionTaskLaw;
using control::OperatorHand;
using control::OperatorHandLaw;
using control::PostureTask;
using control::PostureTaskLaw;
using control::TaskHierarchy;
using control::TaskHierarchyOptions;

template <class Block, class Getter>
auto Port(Getter getter) {
  return [getter](const Block& b) -> decltype(auto) { return (b.*getter)().port(); };
}

void BindControlBlocks(py::module_& m) {
  const auto ref = py::return_value_policy::reference_internal;
  py::class_<FieldAtToolSampler, systems::LeafSystem>(
      m, "FieldAtToolSampler", "dynamics, field → the field at the tool (eq. 2), once per step.")
      .def(py::init<int>(), py::arg("num_joints"))
      .def("get_dynamics_input_port",
           Port<FieldAtToolSampler>(&FieldAtToolSampler::get_dynamics_input_port), ref)
      .def("get_field_input_port",
           Port<FieldAtToolSampler>(&FieldAtToolSampler::get_field_input_port), ref)
      .def("get_field_at_tool_output_port",
           Port<FieldAtToolSampler>(&FieldAtToolSampler::get_field_at_tool_output_port), ref)
      .def("get_level_set_output_port",
           Port<FieldAtToolSampler>(&FieldAtToolSampler::get_level_set_output_port), ref);
  py::class_<ImplicitFunctionTask, systems::LeafSystem>(
      m, "ImplicitFunctionTask",
      "dynamics, field at the tool → the IF task (J_IF, J̇_IF q̇, ẍ_ref): eq. 15 (use_feed_forward) "
      "or 17. parameters: kp, kd, normalize_level, min_jacobian_norm.")
      .def(py::init([](int n, py::handle parameters, bool use_feed_forward) {
             auto p = OptionsFromDict<ImplicitFunctionTaskLaw::Parameters>(
                 parameters, "ImplicitFunctionTask parameters");
             p.use_feed_forward = use_feed_forward;
             return std::make_unique<ImplicitFunctionTask>(n, p);
           }),
           py::arg("num_joints"), py::arg("parameters") = py::none(),
           py::arg("use_feed_forward") = true)
      .def("get_dynamics_input_port",
           Port<ImplicitFunctionTask>(&ImplicitFunctionTask::get_dynamics_input_port), ref)
      .def("get_field_at_tool_input_port",
           Port<ImplicitFunctionTask>(&ImplicitFunctionTask::get_field_at_tool_input_port), ref)
      .def("get_task_output_port",
           Port<ImplicitFunctionTask>(&ImplicitFunctionTask::get_task_output_port), ref)
      .def("get_state_output_port",
           Port<ImplicitFunctionTask>(&ImplicitFunctionTask::get_state_output_port), ref);
  py::class_<CartesianTask, systems::LeafSystem>(
      m, "CartesianTask", "dynamics, target [x; ẋ; ẍ] → the Cartesian task. parameters: kp, kd.")
      .def(py::init([](int n, py::handle parameters) {
             return std::make_unique<CartesianTask>(
                 n, OptionsFromDict<CartesianTaskLaw::Parameters>(parameters,
                                                                  "CartesianTask parameters"));
           }),
           py::arg("num_joints"), py::arg("parameters") = py::none())
      .def("get_dynamics_input_port", Port<CartesianTask>(&CartesianTask::get_dynamics_input_port),
           ref)
      .def(
          "get_target_input_port",
          [](const CartesianTask& t) -> const systems::InputPort& {
            return t.get_target_input_port();
          },
          ref)
      .def("get_task_output_port", Port<CartesianTask>(&CartesianTask::get_task_output_port), ref);
  py::class_<CartesianTangentTask, systems::LeafSystem>(
      m, "CartesianTangentTask",
      "dynamics, field at the tool, target → the tangent-plane task (eq. 20). parameters: kp, kd, "
      "min_gradient_norm.")
      .def(py::init([](int n, py::handle parameters, double frame_update_period) {
             return std::make_unique<CartesianTangentTask>(
                 n,
                 OptionsFromDict<CartesianTangentTaskLaw::Parameters>(
                     parameters, "CartesianTangentTask parameters"),
                 frame_update_period);
           }),
           py::arg("num_joints"), py::arg("parameters") = py::none(),
           py::arg("frame_update_period") = 1e-3)
      .def("get_dynamics_input_port",
           Port<CartesianTangentTask>(&CartesianTangentTask::get_dynamics_input_port), ref)
      .def("get_field_at_tool_input_port",
           Port<CartesianTangentTask>(&CartesianTangentTask::get_field_at_tool_input_port), ref)
      .def(
          "get_target_input_port",
          [](const CartesianTangentTask& t) -> const systems::InputPort& {
            return t.get_target_input_port();
          },
          ref)
      .def("get_task_output_port",
           Port<CartesianTangentTask>(&CartesianTangentTask::get_task_output_port), ref);
  py::class_<PostureTask, systems::LeafSystem>(
      m, "PostureTask", "robot state, q_desired → the posture task. parameters: kp, kd.")
      .def(py::init([](int n, py::handle parameters) {
             return std::make_unique<PostureTask>(n, OptionsFromDict<PostureTaskLaw::Parameters>(
                                                         parameters, "PostureTask parameters"));
           }),
           py::arg("num_joints"), py::arg("parameters") = py::none())
      .def("get_robot_state_input_port",
           Port<PostureTask>(&PostureTask::get_robot_state_input_port), ref)
      .def("get_q_desired_input_port", Port<PostureTask>(&PostureTask::get_q_desired_input_port),
           ref)
      .def("get_task_output_port", Port<PostureTask>(&PostureTask::get_task_output_port), ref);
  py::class_<TaskHierarchy, systems::LeafSystem>(
      m, "TaskHierarchy",
      "dynamics, one task per level (highest priority first) → torque (eq. 18–21). options: "
      "compensate_gravity, compensate_coriolis, compensation_space, singular_value_tolerance, "
      "factorization, projected_jacobians.")
      .def(py::init([](int n, std::vector<int> dimensions, py::handle options) {
             return std::make_unique<TaskHierarchy>(
                 n, std::move(dimensions),
                 OptionsFromDict<TaskHierarchyOptions>(options, "TaskHierarchy options"));
           }),
           py::arg("num_joints"), py::arg("task_dimensions"), py::arg("options") = py::none())
      .def("get_dynamics_input_port", Port<TaskHierarchy>(&TaskHierarchy::get_dynamics_input_port),
           ref)
      .def(
          "get_task_input_port",
          [](const TaskHierarchy& h, int level) -> const systems::InputPort& {
            return h.get_task_input_port(level).port();
          },
          py::arg("level"), ref)
      .def("get_torque_output_port", Port<TaskHierarchy>(&TaskHierarchy::get_torque_output_port),
           ref);
  py::class_<OperatorHand, systems::LeafSystem>(
      m, "OperatorHand",
      "dynamics, hand target → the operator's force on the tool (a saturated spring-damper). "
      "parameters: stiffness, damping, max_force.")
      .def(py::init([](py::handle parameters, int hand_target_size) {
             return std::make_unique<OperatorHand>(
                 OptionsFromDict<OperatorHandLaw::Parameters>(parameters, "OperatorHand parameters",
                                                              {.max_force = 20.0}),
                 hand_target_size);
           }),
           py::arg("parameters") = py::none(), py::arg("hand_target_size") = 9)
      .def("get_dynamics_input_port", &OperatorHand::get_dynamics_input_port, ref)
      .def("get_hand_target_input_port", &OperatorHand::get_hand_target_input_port, ref)
      .def("get_force_output_port", &OperatorHand::get_force_output_port, ref);
  m.def(
      "task_hierarchy_options",
      [](py::handle options) {
        return OptionsToDict(
            OptionsFromDict<TaskHierarchyOptions>(options, "TaskHierarchy options"));
      },
      py::arg("options") = py::none(), "The TaskHierarchy's options as a dict (every key).");
}

}  // namespace

void BindControl(py::module_& m) {
  py::class_<HandsOnControllerOptions>(m, "HandsOnControllerOptions")
      .def(py::init<>())
      .def_readwrite("engage_level", &HandsOnControllerOptions::engage_level)
      .def_readwrite("disengage_level", &HandsOnControllerOptions::disengage_level)
      .def_readwrite("posture_target", &HandsOnControllerOptions::posture_target)
      .def_readwrite("use_witnesses", &HandsOnControllerOptions::use_witnesses)
      .def_readwrite("mode_update_period", &HandsOnControllerOptions::mode_update_period)
      .def_property(
          "implicit_function_kp",
          [](const HandsOnControllerOptions& o) { return o.implicit_function.kp; },
          [](HandsOnControllerOptions& o, double kp) { o.implicit_function.kp = kp; },
          "Kp of the implicit-function task (eq. 15)")
      .def_property(
          "implicit_function_kd",
          [](const HandsOnControllerOptions& o) { return o.implicit_function.kd; },
          [](HandsOnControllerOptions& o, double kd) { o.implicit_function.kd = kd; },
          "Kd of the implicit-function task (eq. 15)");

  const auto ref = py::return_value_policy::reference_internal;
#define DAC_PORT(getter, Kind) \
  def(                         \
      #getter, [](const HandsOnController& c) -> const Kind& { return c.getter(); }, ref)
  py::class_<HandsOnController, systems::Diagram>(
      m, "HandsOnController", "Free and constrained modes on the metaball field (paper §III).")
      .def(py::init<int, const HandsOnControllerOptions&>(), py::arg("num_joints"),
           py::arg("options") = HandsOnControllerOptions{})
      .def(py::init([](int n, const py::dict& options, bool use_feed_forward) {
             auto o =
                 OptionsFromDict<HandsOnControllerOptions>(options, "HandsOnController options");
             o.implicit_function.use_feed_forward = use_feed_forward;
             return std::make_unique<HandsOnController>(n, o);
           }),
           py::arg("num_joints"), py::arg("options"), py::arg("use_feed_forward"),
           "options: a dict of the controller section's keys (f_engage, f_disengage, "
           "implicit_function, cartesian, tangent, posture, hierarchy, use_witnesses, "
           "mode_update_period); use_feed_forward: eq. (15) (true) or eq. (17) (false).")
      .DAC_PORT(get_dynamics_input_port, InputPort)
      .DAC_PORT(get_robot_state_input_port, InputPort)
      .DAC_PORT(get_field_input_port, InputPort)
      .DAC_PORT(get_torque_output_port, OutputPort)
      .DAC_PORT(get_mode_output_port, OutputPort)
      .DAC_PORT(get_level_set_output_port, OutputPort)
      .DAC_PORT(get_last_switch_output_port, OutputPort);
#undef DAC_PORT
  BindControlBlocks(m);
}

}  // namespace dac::python
