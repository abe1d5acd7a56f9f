/// The simulated arm's departures from the controller's model from Python (diagrams/
/// plant_effects.h): the plant section as a dict of the keys PlantConfig's VisitFields declares
/// (the same as a --config file's `plant:`), the robot block it asks for, its perturbed model, the
/// controller's dynamics and the torque path (hold, friction, torque noise) added to one's own
/// diagram.

#include <string>

#include "dac/diagrams/experiment_diagram.h"
#include "dac/diagrams/plant_effects.h"
#include "dac/systems/framework/diagram_builder.h"
#include "internal/bindings.h"
#include "internal/options.h"

namespace dac::python {

using diagrams::PlantConfig;
using multibody::RobotModel;
using multibody::RobotSystem;

namespace {

PlantConfig Plant(py::handle plant) { return OptionsFromDict<PlantConfig>(plant, "plant"); }

}  // namespace

void BindPlantEffects(py::module_& m) {
  m.def(
      "plant_config", [](py::handle plant) { return OptionsToDict(Plant(plant)); },
      py::arg("plant") = py::none(), "The plant section with every key (defaults filled in).");
  m.def(
      "make_plant_robot",
      [](py::handle plant, const RobotModel& model, const Eigen::VectorXd& initial_positions) {
        return diagrams::PlantRobotChoice(Plant(plant)).make(model, initial_positions);
      },
      py::arg("plant"), py::arg("model"), py::arg("initial_positions"),
      "The robot block plant['dynamics'] asks for (nominal: MultibodyPlant; simbody: "
      "SimbodyPlant), at rest at initial_positions.");
  m.def(
      "load_arm",
      [](py::handle arm) {
        return diagrams::LoadArm(OptionsFromDict<diagrams::ArmConfig>(arm, "arm"), "arm");
      },
      py::arg("arm"),
      "The robot model of an arm section (urdf, gravity, joint_damping, armature; "
      "initial_positions is the robot block's): the scenarios' nominal model.");
  m.def(
      "load_plant_model",
      [](py::handle arm, py::handle plant, const RobotModel& nominal) {
        const auto a = OptionsFromDict<diagrams::ArmConfig>(arm, "arm");
        return diagrams::LoadPlantModel(a, Plant(plant), nominal, "plant");
      },
      py::arg("arm"), py::arg("plant"), py::arg("nominal"),
      "The plant's model: `nominal` itself, or arm['urdf'] with its inertials perturbed by "
      "mass_percent, com_offset_m, inertia_percent.");
  m.def(
      "add_controller_dynamics",
      [](systems::DiagramBuilder& builder, py::handle plant, const RobotModel& nominal,
         RobotSystem& robot) -> const systems::OutputPort& {
        return diagrams::AddControllerDynamics(&builder, Plant(plant), nominal, &robot).port();
      },
      py::arg("builder"), py::arg("plant"), py::arg("nominal"), py::arg("robot"),
      py::return_value_policy::reference, py::keep_alive<0, 1>(),
      "The dynamics the controller reads: robot's, or the nominal model's at the robot's state "
      "for a perturbed plant.");
  m.def(
      "add_plant_torque_path",
      [](systems::DiagramBuilder& builder, py::handle plant, const systems::OutputPort& command,
         double controller_period, RobotSystem& robot) -> const systems::OutputPort& {
        const PlantConfig p = Plant(plant);
        diagrams::CheckPlantConfig(p, robot.num_joints(), controller_period, "plant");
        return diagrams::AddPlantTorquePath(&builder, p,
                                            systems::OutputPortOf<Eigen::VectorXd>(command),
                                            controller_period, &robot)
            .port();
      },
      py::arg("builder"), py::arg("plant"), py::arg("command"), py::arg("controller_period"),
      py::arg("robot"), py::return_value_policy::reference, py::keep_alive<0, 1>(),
      "command → torque_hold (the controller period) [→ friction, torque_noise, plant_torque] → "
      "robot.torque; returns the hold's output (the command as delivered).");
}

}  // namespace dac::python
