#pragma once
/// ExperimentDiagram — what every experiment builder of this folder returns, the output ports
/// every experiment diagram exports (so one recorder measures them all), and the small config
/// pieces the scenarios share.
///
/// Exported outputs (by name, in this order):
///   "tool_position"    vector[3]      tool point of the robot (m)
///   "target_position"  vector[3]      commanded tool position: the x task's target (planar runs)
///                                     or the operator's hand (LWR)
///   "user_force"       vector[3]      force of the operator's hand on the tool (N; 0 without)
///   "engaged"          vector[1]      1 while the constraint (IF) task is on
///   "level_set"        vector[1]      f at the tool point of the field the controller sees
///   "torque"           vector[n]      joint torque applied to the robot (after the hold)
///   "true_field"       ImplicitField  metaball field over the TRUE surface points (measurement)
///   "field"            ImplicitField  the field the controller sees
///   "robot_state"      RobotState
///
/// Builders only wire blocks (STYLE: diagrams/ holds no math of its own). Bad configs are
/// rejected by the blocks' constructors (std::invalid_argument naming the option) or here for
/// what only the wiring knows (sizes against the robot's joint count), naming the config key.

#include <memory>
#include <string>

#include <Eigen/Core>

#include "dac/diagrams/robot_choice.h"
#include "dac/systems/framework/diagram.h"
#include "dac/systems/framework/diagram_builder.h"
#include "dac/systems/framework/option_fields.h"
#include "dac/systems/multibody/robot_model.h"

namespace dac::diagrams {

inline constexpr const char* kExperimentOutputs[] = {
    "tool_position", "target_position", "user_force", "engaged",    "level_set",
    "torque",        "true_field",      "field",      "robot_state"};

struct ExperimentDiagram {
  std::unique_ptr<systems::Diagram> diagram;
  multibody::RobotModel model;  ///< the robot as the scenario loaded it
  double threshold = 0.0;       ///< T of the controller's field, eq. (3)
  /// Unit normal of the TRUE surface on the side the tool comes from (the phantom's normal):
  /// a tool point x is through the surface when (x − nearest true point)·n < 0. Zero: unknown.
  Eigen::Vector3d surface_normal = Eigen::Vector3d::Zero();
};

/// The robot arm of a scenario.
struct ArmConfig {
  /// A URDF file, or a model shipped in the library (package_data.h: package://dac/models/...);
  /// each scenario defaults to one of those.
  std::string urdf;
  Eigen::Vector3d gravity{0.0, 0.0, -9.81};
  Eigen::VectorXd initial_positions;  ///< q(0), size n (the robot starts at rest)
  Eigen::VectorXd joint_damping;      ///< empty: the URDF's
  /// Rotor inertia per joint added to A's diagonal (RobotModelOptions::armature); empty: none.
  Eigen::VectorXd armature;
};

/// a sin(2π f t + φ) + b on each entry.
struct Sinusoid3 {
  Eigen::Vector3d amplitude = Eigen::Vector3d::Zero();
  Eigen::Vector3d frequency_hz = Eigen::Vector3d::Zero();
  Eigen::Vector3d phase = Eigen::Vector3d::Zero();
  Eigen::Vector3d bias = Eigen::Vector3d::Zero();
};

struct Sinusoid1 {
  double amplitude = 0.0;
  double frequency_hz = 0.0;
  double phase = 0.0;
  double bias = 0.0;
};

/// The planar experiments' x task: x_des(t) = centre + amplitude·sin(2π f t + phase), fed
/// forward with its velocity and acceleration (CartesianTask on the x axis).
struct XTaskConfig {
  double centre = 0.6;
  double amplitude = 0.1;
  double frequency_hz = 0.25;
  double phase = 1.5707963267948966;  ///< π/2: x_des(0) = centre + amplitude, ẋ_des(0) = 0
  double kp = 400.0;
  double kd = 40.0;
};

struct PostureConfig {
  double kp = 25.0;
  double kd = 10.0;
  Eigen::VectorXd target;  ///< q_des, size n; empty: zero
};

// The fields of the scenario-level structs above, their ranges and rules
// (systems/framework/option_fields.h): one declaration for the config files and the checks.

template <class V>
void VisitFields(V& v, ArmConfig& a) {
  using systems::Limits;
  v.String("urdf", a.urdf);
  v.Vector3("gravity", a.gravity);
  v.Vector("initial_positions", a.initial_positions);
  v.Vector("joint_damping", a.joint_damping, systems::kAnyLengthOrEmpty, Limits::NonNegative());
  v.Vector("armature", a.armature, systems::kAnyLengthOrEmpty, Limits::NonNegative());
}

template <class V>
void VisitFields(V& v, Sinusoid1& m) {
  v.Number("amplitude", m.amplitude);
  v.Number("frequency_hz", m.frequency_hz, systems::Limits::NonNegative());
  v.Number("phase", m.phase);
  v.Number("bias", m.bias);
}

template <class V>
void VisitFields(V& v, Sinusoid3& m) {
  v.Vector3("amplitude", m.amplitude);
  v.Vector3("frequency_hz", m.frequency_hz, systems::Limits::NonNegative());
  v.Vector3("phase", m.phase);
  v.Vector3("bias", m.bias);
}

template <class V>
void VisitFields(V& v, XTaskConfig& x) {
  using systems::Limits;
  v.Number("centre", x.centre);
  v.Number("amplitude", x.amplitude);
  v.Number("frequency_hz", x.frequency_hz, Limits::NonNegative());
  v.Number("phase", x.phase);
  v.Number("kp", x.kp, Limits::NonNegative());
  v.Number("kd", x.kd, Limits::NonNegative());
}

template <class V>
void VisitFields(V& v, PostureConfig& p) {
  using systems::Limits;
  v.Number("kp", p.kp, Limits::NonNegative());
  v.Number("kd", p.kd, Limits::NonNegative());
  v.Vector("target", p.target, systems::kAnyLengthOrEmpty);
}

/// Loads the arm's model (gravity from the config). Throws naming `scenario`.arm.urdf.
/// Models are parsed once per (path, gravity, joint_damping, armature) and shared (RobotModel is
/// an immutable shared handle): a thread-safe cache, so many runs of one process parse a URDF
/// once. A file is not re-read when it changes during the process.
multibody::RobotModel LoadArm(const ArmConfig& arm, const std::string& scenario);

/// Checks a vector's size against the robot (empty allowed if `may_be_empty`); throws
/// std::invalid_argument naming `key`.
void CheckSize(const Eigen::VectorXd& v, int n, const std::string& key, bool may_be_empty);

/// Adds the robot block (named "robot") made by `choice`, checking its joint count against the
/// model's.
multibody::RobotSystem* AddRobot(systems::DiagramBuilder* builder, const RobotChoice& choice,
                                 const multibody::RobotModel& model,
                                 const Eigen::VectorXd& initial_positions);

}  // namespace dac::diagrams
