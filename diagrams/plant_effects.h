#pragma once
/// PlantConfig — what makes the simulated robot differ from the model its controller uses (model
/// mismatch and drive effects), and the wiring that puts it into a scenario's diagram. The
/// controller always keeps the scenario's nominal model; only the plant changes. Every default is
/// "no effect", and then the diagram is exactly the scenario's own (no block added).
///
///   dynamics         PlantDynamics::kNominal ("nominal"): MultibodyPlant; kSimbody ("simbody"):
///                    dac::simbody's SimbodyPlant (Simbody's own forward dynamics). BuildLwrPhantom
///                    takes the robot block from its RobotChoice — PlantRobotChoice(plant) makes
///                    it from this config — and refuses one of the wrong kind (RobotChoice::kind).
///   mass_percent, com_offset_m, inertia_percent
///                    the plant is built from the scenario's URDF with each link's inertial
///                    perturbed (multibody::PerturbUrdfInertials, from `seed`); the controller
///                    reads the nominal model's dynamics at the plant's state through a
///                    RobotDynamicsEvaluator ("controller_model"), as on the hardware, where the
///                    controller's model is evaluated at the measured joints (the hand reads the
///                    plant's: same kinematics, the true tool)
///   torque_noise_sigma  σ of a Gaussian torque disturbance per joint (N m), drawn afresh each
///                    controller period and held over it (GaussianNoiseSource "torque_noise")
///   coulomb_friction, friction_velocity, viscous_friction
///                    joint friction τ_f = −τ_c tanh(q̇ / v_s) − b q̇ (multibody::JointFriction
///                    "friction"; the tanh is a modelling choice that keeps the right-hand side
///                    smooth, see joint_friction.h)
///   period_jitter    the controller's torque reaches the arm a random delay in [0, jitter) after
///                    each tick (JitteredHold in place of the ZeroOrderHold "torque_hold": a
///                    block after the hold could not sample it at the tick, when the hold's new
///                    value is not there yet; see jittered_hold.h for why a delayed command and not
///                    jittered sampling)
///   seed             of the perturbation, the noise and the delays (three independent streams)
///
/// A per-joint key (torque_noise_sigma, coulomb_friction, viscous_friction) is empty (none), one
/// value (every joint) or one per joint.
///
/// Wiring when a torque effect is on (lwr_phantom.cpp):
///   controller.torque → torque_hold (ZeroOrderHold, or JitteredHold) → plant_torque (Adder:
///   command + friction + noise) → robot.torque;  robot.v → friction
/// The exported "torque" stays the command as delivered (the hold's output): the disturbances
/// are the plant's, not something the controller commands.

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>

#include <Eigen/Core>

#include "dac/diagrams/experiment_diagram.h"
#include "dac/diagrams/robot_choice.h"
#include "dac/systems/framework/diagram_builder.h"
#include "dac/systems/framework/option_fields.h"
#include "dac/systems/framework/output_port.h"
#include "dac/systems/multibody/robot_model.h"
#include "dac/systems/multibody/robot_state.h"
#include "dac/systems/multibody/robot_system.h"

namespace dac::diagrams {

/// The plant's forward dynamics; its names (in configs and messages) are kPlantDynamicsNames.
enum class PlantDynamics { kNominal, kSimbody };
inline constexpr std::array<std::pair<PlantDynamics, std::string_view>, 2> kPlantDynamicsNames{
    {{PlantDynamics::kNominal, "nominal"}, {PlantDynamics::kSimbody, "simbody"}}};

struct PlantConfig {
  PlantDynamics dynamics = PlantDynamics::kNominal;
  double mass_percent = 0.0;           ///< [0, 100)
  double com_offset_m = 0.0;           ///< ≥ 0 (m)
  double inertia_percent = 0.0;        ///< [0, 100)
  Eigen::VectorXd torque_noise_sigma;  ///< N m, ≥ 0; empty, 1 or n entries
  Eigen::VectorXd coulomb_friction;    ///< τ_c, N m, ≥ 0; empty, 1 or n entries
  double friction_velocity = 0.01;     ///< v_s, rad/s, > 0
  Eigen::VectorXd viscous_friction;    ///< b, N m s/rad, ≥ 0; empty, 1 or n entries
  double period_jitter = 0.0;          ///< s, [0, controller period)
  std::uint64_t seed = 0;

  bool PerturbsModel() const;
  bool HasNoise() const;
  bool HasFriction() const;
  bool HasJitter() const;
};

/// The fields of PlantConfig and their ranges (option_fields.h); the per-joint keys take one
/// number (every joint) or a list (one per joint). What only the wiring knows (the joint count,
/// period_jitter below the controller period) is checked by CheckPlantConfig.
template <class V>
void VisitFields(V& v, PlantConfig& p) {
  using systems::Limits;
  v.Choice("dynamics", p.dynamics, kPlantDynamicsNames);
  v.Number("mass_percent", p.mass_percent, Limits{0.0, 100.0, false, true});
  v.Number("com_offset_m", p.com_offset_m, Limits::NonNegative());
  v.Number("inertia_percent", p.inertia_percent, Limits{0.0, 100.0, false, true});
  v.Vector("torque_noise_sigma", p.torque_noise_sigma, systems::kScalarOrAnyLengthOrEmpty,
           Limits::NonNegative());
  v.Vector("coulomb_friction", p.coulomb_friction, systems::kScalarOrAnyLengthOrEmpty,
           Limits::NonNegative());
  v.Number("friction_velocity", p.friction_velocity, Limits::Positive());
  v.Vector("viscous_friction", p.viscous_friction, systems::kScalarOrAnyLengthOrEmpty,
           Limits::NonNegative());
  v.Number("period_jitter", p.period_jitter, Limits::NonNegative());
  v.Integer("seed", p.seed);
}

/// A per-joint key as n values: empty → zeros, one value → n copies, n values → themselves.
/// Throws std::invalid_argument naming `key` for any other size.
Eigen::VectorXd PerJoint(const Eigen::VectorXd& value, int n, const std::string& key);

/// Checks every key against the robot (n joints) and the controller period; throws
/// std::invalid_argument naming `scenario`: 'plant.<key>'.
void CheckPlantConfig(const PlantConfig& plant, int n, double controller_period,
                      const std::string& scenario);

/// The plant's model: `nominal` itself without an inertial perturbation, else arm.urdf with its
/// inertials perturbed, loaded with nominal's options (gravity, damping, armature, tool).
multibody::RobotModel LoadPlantModel(const ArmConfig& arm, const PlantConfig& plant,
                                     const multibody::RobotModel& nominal,
                                     const std::string& scenario);

/// The robot block `plant.dynamics` asks for: RobotChoice::SimulatedPlant for kNominal,
/// RobotChoice::SimbodyPlant (its "dynamics" output from the handed model's recursions: the
/// controller's numbers come from RobotModel in every case, only the integrated physics is
/// Simbody's) for kSimbody; a build without Simbody throws std::invalid_argument for kSimbody.
/// The scenario hands it the plant's model, nominal or perturbed.
RobotChoice PlantRobotChoice(const PlantConfig& plant);

/// Throws std::invalid_argument, naming `scenario`'s 'plant.dynamics', when `choice` makes a
/// robot of another kind than `plant.dynamics` asks for (kSimbody with a MultibodyPlant: the
/// choice was not made by PlantRobotChoice).
void CheckPlantRobot(const PlantConfig& plant, const RobotChoice& choice,
                     const std::string& scenario);

/// The dynamics the controller reads: robot.dynamics, or, for a perturbed plant, the nominal
/// model's at the robot's state (a RobotDynamicsEvaluator "controller_model" added to `builder`).
systems::OutputPortOf<multibody::RobotDynamics> AddControllerDynamics(
    systems::DiagramBuilder* builder, const PlantConfig& plant,
    const multibody::RobotModel& nominal, multibody::RobotSystem* robot);

/// The torque path from the controller's `command` to robot.torque (see the header comment):
/// adds "torque_hold" and, when on, "friction", "torque_noise", "plant_torque". Returns the
/// hold's output (the command as delivered).
systems::OutputPortOf<Eigen::VectorXd> AddPlantTorquePath(
    systems::DiagramBuilder* builder, const PlantConfig& plant,
    const systems::OutputPortOf<Eigen::VectorXd>& command, double controller_period,
    multibody::RobotSystem* robot);

}  // namespace dac::diagrams
