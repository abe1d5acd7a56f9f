/// The control blocks from Python: the HandsOnController (the paper's §III controller, a diagram
/// of its task laws and hierarchy) with its options.

#include "dac/systems/control/hands_on_controller.h"
#include "internal/bindings.h"

namespace dac::python {

using control::HandsOnController;
using control::HandsOnControllerOptions;
using systems::InputPort;
using systems::OutputPort;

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
      .DAC_PORT(get_dynamics_input_port, InputPort)
      .DAC_PORT(get_robot_state_input_port, InputPort)
      .DAC_PORT(get_field_input_port, InputPort)
      .DAC_PORT(get_torque_output_port, OutputPort)
      .DAC_PORT(get_mode_output_port, OutputPort)
      .DAC_PORT(get_level_set_output_port, OutputPort);
#undef DAC_PORT
}

}  // namespace dac::python
