/// The robots from Python: a RobotModel from a URDF file or a package URI
/// (package://dac/models/lwr4plus.urdf), the two simulated plants — MultibodyPlant (dac's own
/// recursions) and SimbodyPlant (Simbody's, when the build has dac::simbody) — and the ports every
/// robot block has (RobotSystem).

#include <optional>
#include <string>

#include "dac/diagrams/package_data.h"
#include "dac/systems/multibody/multibody_plant.h"
#include "dac/systems/multibody/robot_model.h"
#include "dac/systems/multibody/robot_system.h"
#include "dac/systems/multibody/simulated_robot.h"
#if DAC_PYTHON_WITH_SIMBODY
#include "dac/systems/multibody/simbody/simbody_plant.h"
#endif
#include "internal/bindings.h"

namespace dac::python {

using multibody::MultibodyPlant;
using multibody::RobotModel;
using multibody::RobotSystem;
using systems::InputPort;
using systems::OutputPort;

void BindMultibody(py::module_& m) {
  py::class_<RobotModel>(m, "RobotModel", "A robot's kinematics and dynamics from a URDF.")
      .def_static(
          "FromUrdf", [](const std::string& urdf) { return diagrams::LoadRobotModel(urdf); },
          py::arg("urdf"), "A URDF file or a package URI (package://dac/models/lwr4plus.urdf).")
      .def("num_joints", &RobotModel::num_joints);
  m.def("PackageUris", &diagrams::PackageUris, "The data files built into the package.");

  const auto ref = py::return_value_policy::reference_internal;
#define DAC_PORT(Class, getter, Kind) \
  def(                                \
      #getter, [](const Class& s) -> const Kind& { return s.getter(); }, ref)
  py::class_<RobotSystem, systems::LeafSystem>(m, "RobotSystem", "The ports every robot block has.")
      .def("num_joints", &RobotSystem::num_joints)
      .DAC_PORT(RobotSystem, get_torque_input_port, InputPort)
      .DAC_PORT(RobotSystem, get_tool_force_input_port, InputPort)
      .DAC_PORT(RobotSystem, get_state_output_port, OutputPort)
      .DAC_PORT(RobotSystem, get_positions_output_port, OutputPort)
      .DAC_PORT(RobotSystem, get_velocities_output_port, OutputPort)
      .DAC_PORT(RobotSystem, get_tool_position_output_port, OutputPort)
      .DAC_PORT(RobotSystem, get_robot_state_output_port, OutputPort)
      .DAC_PORT(RobotSystem, get_dynamics_output_port, OutputPort);
#undef DAC_PORT
  py::class_<multibody::SimulatedRobot, RobotSystem>(m, "SimulatedRobot");
  py::class_<MultibodyPlant, multibody::SimulatedRobot>(m, "MultibodyPlant",
                                                        "The simulated arm (systems/multibody).")
      .def(py::init([](RobotModel model, std::optional<Eigen::VectorXd> q0,
                       std::optional<Eigen::VectorXd> damping) {
             multibody::MultibodyPlantOptions options;
             if (q0) options.initial_positions = *q0;
             if (damping) options.joint_damping = *damping;
             return std::make_unique<MultibodyPlant>(std::move(model), options);
           }),
           py::arg("model"), py::arg("initial_positions") = py::none(),
           py::arg("joint_damping") = py::none());
#if DAC_PYTHON_WITH_SIMBODY
  py::class_<simbody::SimbodyPlant, multibody::SimulatedRobot>(
      m, "SimbodyPlant", "The simulated arm on Simbody's dynamics (systems/multibody/simbody).")
      .def(py::init([](RobotModel model, std::optional<Eigen::VectorXd> q0,
                       std::optional<Eigen::VectorXd> damping) {
             simbody::SimbodyPlantOptions options;
             if (q0) options.initial_positions = *q0;
             if (damping) options.joint_damping = *damping;
             return std::make_unique<simbody::SimbodyPlant>(std::move(model), options);
           }),
           py::arg("model"), py::arg("initial_positions") = py::none(),
           py::arg("joint_damping") = py::none());
#endif
  m.attr("HAS_SIMBODY") = py::bool_(DAC_PYTHON_WITH_SIMBODY != 0);
}

}  // namespace dac::python
