#include "dac/diagrams/plant_effects.h"

#include "dac/diagrams/package_data.h"

#include <cmath>
#include <stdexcept>
#include <vector>

#include "dac/systems/multibody/joint_friction.h"
#include "dac/systems/multibody/multibody_plant.h"
#include "dac/systems/multibody/robot_dynamics_evaluator.h"
#include "dac/systems/multibody/urdf_perturbation.h"
#include "dac/systems/primitives/adder.h"
#include "dac/systems/primitives/gaussian_noise_source.h"
#include "dac/systems/primitives/jittered_hold.h"
#include "dac/systems/primitives/zero_order_hold.h"

namespace dac::diagrams {

namespace {

bool AnyNonZero(const Eigen::VectorXd& v) { return v.size() > 0 && (v.array() != 0.0).any(); }

[[noreturn]] void Bad(const std::string& scenario, const std::string& key,
                      const std::string& message) {
  throw std::invalid_argument(scenario + ": 'plant." + key + "' " + message);
}

// A per-joint key's size against the robot (its entries' range is VisitFields').
void CheckJointValues(const Eigen::VectorXd& v, int n, const std::string& scenario,
                      const std::string& key) {
  try {
    PerJoint(v, n, key);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(scenario + ": " + e.what());
  }
}

}  // namespace

bool PlantConfig::PerturbsModel() const {
  return mass_percent != 0.0 || com_offset_m != 0.0 || inertia_percent != 0.0;
}
bool PlantConfig::HasNoise() const { return AnyNonZero(torque_noise_sigma); }
bool PlantConfig::HasFriction() const {
  return AnyNonZero(coulomb_friction) || AnyNonZero(viscous_friction);
}
bool PlantConfig::HasJitter() const { return period_jitter != 0.0; }

Eigen::VectorXd PerJoint(const Eigen::VectorXd& value, int n, const std::string& key) {
  if (value.size() == 0) return Eigen::VectorXd::Zero(n);
  if (value.size() == 1) return Eigen::VectorXd::Constant(n, value[0]);
  if (value.size() == n) return value;
  throw std::invalid_argument("'plant." + key + "' has " + std::to_string(value.size()) +
                              " entries: give one value (every joint) or " + std::to_string(n) +
                              " (one per joint)");
}

void CheckPlantConfig(const PlantConfig& p, int n, double controller_period,
                      const std::string& scenario) {
  // The ranges of VisitFields, named as config keys ("scenario: 'plant.mass_percent' = …").
  systems::OptionChecker checker(scenario, "plant.", true);
  PlantConfig fields = p;
  VisitFields(checker, fields);
  checker.Check(
      p.period_jitter < controller_period, "period_jitter",
      "= " + systems::FormatOptionNumber(p.period_jitter) + " must be below controller_period = " +
          systems::FormatOptionNumber(controller_period) + " (the commands must arrive in order)");
  CheckJointValues(p.torque_noise_sigma, n, scenario, "torque_noise_sigma");
  CheckJointValues(p.coulomb_friction, n, scenario, "coulomb_friction");
  CheckJointValues(p.viscous_friction, n, scenario, "viscous_friction");
}

multibody::RobotModel LoadPlantModel(const ArmConfig& arm, const PlantConfig& plant,
                                     const multibody::RobotModel& nominal,
                                     const std::string& scenario) {
  if (!plant.PerturbsModel()) return nominal;
  std::string urdf_text;
  try {
    urdf_text = ReadDataFile(arm.urdf);
  } catch (const std::exception& e) {
    throw std::invalid_argument(scenario + ": 'arm.urdf': " + e.what() +
                                " (read for the perturbed plant)");
  }
  const multibody::InertialPerturbation perturbation{.mass_percent = plant.mass_percent,
                                                     .com_offset_m = plant.com_offset_m,
                                                     .inertia_percent = plant.inertia_percent};
  multibody::RobotModelOptions options;
  options.gravity = nominal.gravity();
  options.joint_damping = nominal.joint_damping();
  options.armature = nominal.armature();
  options.tool_link = nominal.link_names()[static_cast<std::size_t>(nominal.tool().link)];
  options.tool_point = nominal.tool().point;
  try {
    return multibody::RobotModel::FromUrdfString(
        multibody::PerturbUrdfInertials(urdf_text, perturbation, plant.seed), options,
        arm.urdf + " (inertials perturbed, seed " + std::to_string(plant.seed) + ")");
  } catch (const std::exception& e) {
    throw std::invalid_argument(scenario + ": the perturbed plant ('plant.mass_percent', " +
                                "'plant.com_offset_m', 'plant.inertia_percent'): " + e.what());
  }
}

RobotChoice PlantRobotChoice(const PlantConfig& plant) {
  switch (plant.dynamics) {
    case PlantDynamics::kNominal:
      return RobotChoice::SimulatedPlant();
    case PlantDynamics::kSimbody:
      if (!RobotChoice::HasSimbody()) {
        throw std::invalid_argument(
            "'plant.dynamics' = 'simbody' needs dac::simbody, which this build does not have "
            "(DAC_WITH_SIMBODY=OFF)");
      }
      return RobotChoice::SimbodyPlant(RobotChoice::SimbodyDynamicsOutput::kModel);
  }
  throw std::logic_error("PlantRobotChoice: unknown PlantDynamics");
}

void CheckPlantRobot(const PlantConfig& plant, const RobotChoice& choice,
                     const std::string& scenario) {
  if (plant.dynamics == PlantDynamics::kSimbody && choice.kind == RobotKind::kMultibodyPlant) {
    Bad(scenario, "dynamics",
        "= 'simbody' but the robot is a MultibodyPlant: make the RobotChoice from the "
        "PlantConfig (PlantRobotChoice, dac/diagrams/plant_effects.h)");
  }
}

systems::OutputPortOf<multibody::RobotDynamics> AddControllerDynamics(
    systems::DiagramBuilder* builder, const PlantConfig& plant,
    const multibody::RobotModel& nominal, multibody::RobotSystem* robot) {
  if (!plant.PerturbsModel()) return robot->get_dynamics_output_port();
  auto* evaluator =
      builder->AddNamedSystem<multibody::RobotDynamicsEvaluator>("controller_model", nominal);
  builder->Connect(robot->get_robot_state_output_port(), evaluator->get_robot_state_input_port());
  return evaluator->get_dynamics_output_port();
}

systems::OutputPortOf<Eigen::VectorXd> AddPlantTorquePath(
    systems::DiagramBuilder* builder, const PlantConfig& plant,
    const systems::OutputPortOf<Eigen::VectorXd>& command, double controller_period,
    multibody::RobotSystem* robot) {
  const int n = robot->num_joints();
  std::vector<systems::OutputPortOf<Eigen::VectorXd>> terms;
  if (plant.HasJitter()) {
    auto* hold = builder->AddNamedSystem<systems::JitteredHold>("torque_hold", controller_period, n,
                                                                plant.period_jitter, plant.seed);
    builder->Connect(command, hold->get_input_port());
    terms.push_back(hold->get_output_port());
  } else {
    auto* hold =
        builder->AddNamedSystem<systems::ZeroOrderHold>("torque_hold", controller_period, n);
    builder->Connect(command, hold->get_input_port());
    terms.push_back(hold->get_output_port());
  }
  const systems::OutputPortOf<Eigen::VectorXd> delivered = terms.front();
  if (plant.HasFriction()) {
    auto* friction = builder->AddNamedSystem<multibody::JointFriction>(
        "friction", PerJoint(plant.coulomb_friction, n, "coulomb_friction"),
        PerJoint(plant.viscous_friction, n, "viscous_friction"), plant.friction_velocity);
    builder->Connect(robot->get_velocities_output_port(), friction->get_velocity_input_port());
    terms.push_back(friction->get_torque_output_port());
  }
  if (plant.HasNoise()) {
    auto* noise = builder->AddNamedSystem<systems::GaussianNoiseSource>(
        "torque_noise", PerJoint(plant.torque_noise_sigma, n, "torque_noise_sigma"),
        controller_period, plant.seed);
    terms.push_back(noise->get_output_port());
  }
  if (terms.size() == 1) {
    builder->Connect(delivered, robot->get_torque_input_port());
  } else {
    auto* sum =
        builder->AddNamedSystem<systems::Adder>("plant_torque", static_cast<int>(terms.size()), n);
    for (std::size_t i = 0; i < terms.size(); ++i) {
      builder->Connect(terms[i], sum->get_input_port(static_cast<int>(i)));
    }
    builder->Connect(sum->get_output_port(), robot->get_torque_input_port());
  }
  return delivered;
}

}  // namespace dac::diagrams
