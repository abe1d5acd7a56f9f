#pragma once
// Test helpers for the dac_control blocks: robot models, point clouds, and tiny test blocks
// (continuous plants and sources) to drive the blocks in diagrams. Not mocks: each is a small
// real system with an exact, independently known behaviour.

#include <cmath>
#include <initializer_list>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Core>

#include "dac/systems/constraints/implicit_field.h"
#include "dac/systems/constraints/point_cloud.h"
#include "dac/systems/framework/leaf_system.h"
#include "dac/systems/multibody/robot_model.h"
#include "dac/systems/multibody/robot_state.h"

namespace dac::control::test {

/// Runs f, expects it to throw E, and expects the message to contain every one of `parts` (the
/// names of what is at fault). Returns the message ("" if nothing or something else was thrown).
template <class E, class F>
std::string ExpectThrowNaming(F&& f, std::initializer_list<const char*> parts) {
  try {
    f();
  } catch (const E& e) {
    const std::string what = e.what();
    for (const char* part : parts) {
      EXPECT_NE(what.find(part), std::string::npos) << "'" << part << "' not in: " << what;
    }
    return what;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "threw a different exception: " << e.what();
    return "";
  }
  ADD_FAILURE() << "nothing thrown";
  return "";
}

inline std::string ModelPath(const std::string& file) {
  return std::string(DAC_SOURCE_DIR) + "/systems/multibody/models/" + file;
}

/// planar3 with gravity along −y (joints about z) and no joint damping, so the plant is exactly
/// the model the controllers use.
inline multibody::RobotModel Planar3() {
  multibody::RobotModelOptions options;
  options.gravity = Eigen::Vector3d(0.0, -9.81, 0.0);
  options.joint_damping = Eigen::VectorXd::Zero(3);
  return multibody::RobotModel::FromUrdfFile(ModelPath("planar3.urdf"), options);
}

inline multibody::RobotModel Lwr() {
  return multibody::RobotModel::FromUrdfFile(ModelPath("lwr4plus.urdf"));
}

inline multibody::RobotDynamics DynamicsAt(const multibody::RobotModel& model,
                                           const Eigen::VectorXd& q, const Eigen::VectorXd& v) {
  auto ws = model.MakeWorkspace();
  multibody::RobotDynamics d(model.num_joints());
  model.ComputeDynamics(ws, q, v, d);
  return d;
}

/// A square patch of points in the plane z = z0, centred on (cx, cy), side `side`, spacing h.
inline Eigen::Matrix3Xd PatchPoints(double cx, double cy, double z0, double side, double h) {
  const int per_side = static_cast<int>(std::lround(side / h)) + 1;
  Eigen::Matrix3Xd p(3, per_side * per_side);
  int k = 0;
  for (int i = 0; i < per_side; ++i) {
    for (int j = 0; j < per_side; ++j) {
      p.col(k++) = Eigen::Vector3d(cx - side / 2 + i * h, cy - side / 2 + j * h, z0);
    }
  }
  return p;
}

inline constraints::ImplicitField MakeField(Eigen::Matrix3Xd points, double radius, double r_min) {
  constraints::ImplicitFieldOptions options;
  options.radius = radius;
  options.r_min = r_min;
  return constraints::ImplicitField(constraints::PointCloud(std::move(points)), options);
}

/// A continuous-time robot plant on a RobotModel: state [q; q̇], inputs "torque" (n) and
/// "tool_force" (3, a world-frame force at the tool point), outputs "robot_state" and
/// "dynamics" (RobotModel::ComputeDynamics), both depending on the state only.
class RobotPlant final : public systems::LeafSystem {
 public:
  RobotPlant(multibody::RobotModel model, const Eigen::VectorXd& q0)
      : model_(std::move(model)),
        n_(model_.num_joints()),
        torque_(DeclareVectorInputPort("torque", n_)),
        force_(DeclareVectorInputPort("tool_force", 3)),
        robot_state_(DeclareAbstractOutputPort<multibody::RobotState>(
            "robot_state",
            multibody::RobotState{Eigen::VectorXd::Zero(n_), Eigen::VectorXd::Zero(n_)},
            [this](const systems::Context& c, multibody::RobotState* out) {
              out->q = c.get_continuous_state().head(n_);
              out->v = c.get_continuous_state().tail(n_);
            },
            {systems::DependencyTicket::xc()})),
        dynamics_(DeclareAbstractOutputPort<multibody::RobotDynamics>(
            "dynamics", multibody::RobotDynamics(n_),
            [this](const systems::Context& c, multibody::RobotDynamics* out) {
              model_.ComputeDynamics(Workspace(c), c.get_continuous_state().head(n_),
                                     c.get_continuous_state().tail(n_), *out);
            },
            {systems::DependencyTicket::xc()})) {
    Eigen::VectorXd x0 = Eigen::VectorXd::Zero(2 * n_);
    x0.head(n_) = q0;
    DeclareContinuousState(x0);
    workspace_ = DeclareScratch(std::shared_ptr<multibody::RobotWorkspace>());
  }
  void DoCalcTimeDerivatives(const systems::Context& c,
                             Eigen::Ref<Eigen::VectorXd> xdot) const override {
    multibody::Vector6d wrench = multibody::Vector6d::Zero();
    wrench.tail<3>() = force_.Eval(c);
    xdot.head(n_) = c.get_continuous_state().tail(n_);
    model_.ForwardDynamics(Workspace(c), c.get_continuous_state().head(n_),
                           c.get_continuous_state().tail(n_), torque_.Eval(c), wrench,
                           xdot.tail(n_));
  }
  const multibody::RobotModel& model() const { return model_; }
  const systems::InputPortOf<Eigen::VectorXd>& get_torque_input_port() const { return torque_; }
  const systems::InputPortOf<Eigen::VectorXd>& get_tool_force_input_port() const { return force_; }
  const systems::OutputPortOf<multibody::RobotState>& get_robot_state_output_port() const {
    return robot_state_;
  }
  const systems::OutputPortOf<multibody::RobotDynamics>& get_dynamics_output_port() const {
    return dynamics_;
  }

 private:
  multibody::RobotWorkspace& Workspace(const systems::Context& c) const {
    auto& ws = c.get_mutable_scratch<std::shared_ptr<multibody::RobotWorkspace>>(workspace_);
    if (!ws) ws = std::make_shared<multibody::RobotWorkspace>(model_.MakeWorkspace());
    return *ws;
  }

  multibody::RobotModel model_;
  int n_;
  systems::InputPortOf<Eigen::VectorXd> torque_;
  systems::InputPortOf<Eigen::VectorXd> force_;
  systems::OutputPortOf<multibody::RobotState> robot_state_;
  systems::OutputPortOf<multibody::RobotDynamics> dynamics_;
  int workspace_ = -1;
};

/// A scripted tool point (a 3-"joint" Cartesian robot, J = I, A = I) whose height oscillates:
/// continuous state [z, ż] with z̈ = −ω² (z − z_c), z(0) = z_c + a, so z(t) = z_c + a cos ωt
/// (x, y fixed). Outputs "robot_state" (q = x, q̇ = ẋ) and "dynamics", state only.
class OscillatingProbe final : public systems::LeafSystem {
 public:
  OscillatingProbe(Eigen::Vector2d xy, double center, double amplitude, double omega)
      : xy_(xy),
        center_(center),
        amplitude_(amplitude),
        omega_(omega),
        robot_state_(DeclareAbstractOutputPort<multibody::RobotState>(
            "robot_state",
            multibody::RobotState{Eigen::VectorXd::Zero(3), Eigen::VectorXd::Zero(3)},
            [this](const systems::Context& c, multibody::RobotState* out) {
              out->q << xy_, c.get_continuous_state()[0];
              out->v << 0.0, 0.0, c.get_continuous_state()[1];
            },
            {systems::DependencyTicket::xc()})),
        dynamics_(DeclareAbstractOutputPort<multibody::RobotDynamics>(
            "dynamics", multibody::RobotDynamics(3),
            [this](const systems::Context& c, multibody::RobotDynamics* out) {
              out->mass_matrix.setIdentity();
              out->coriolis.setZero();
              out->gravity.setZero();
              out->tool_jacobian.setIdentity();
              out->tool_position << xy_, c.get_continuous_state()[0];
              out->tool_velocity << 0.0, 0.0, c.get_continuous_state()[1];
              out->tool_bias_acceleration.setZero();
            },
            {systems::DependencyTicket::xc()})) {
    DeclareContinuousState(Eigen::Vector2d(center + amplitude, 0.0));
  }
  const systems::OutputPortOf<multibody::RobotState>& get_robot_state_output_port() const {
    return robot_state_;
  }
  const systems::OutputPortOf<multibody::RobotDynamics>& get_dynamics_output_port() const {
    return dynamics_;
  }
  void DoCalcTimeDerivatives(const systems::Context& c,
                             Eigen::Ref<Eigen::VectorXd> xdot) const override {
    xdot[0] = c.get_continuous_state()[1];
    xdot[1] = -omega_ * omega_ * (c.get_continuous_state()[0] - center_);
  }
  Eigen::Vector3d Position(double t) const {
    return {xy_.x(), xy_.y(), center_ + amplitude_ * std::cos(omega_ * t)};
  }

 private:
  Eigen::Vector2d xy_;
  double center_, amplitude_, omega_;
  systems::OutputPortOf<multibody::RobotState> robot_state_;
  systems::OutputPortOf<multibody::RobotDynamics> dynamics_;
};

/// The same scripted probe without continuous state: the tool position is a function of time,
/// x(t) = (x, y, z_c + a cos ωt) (for discrete-time-only diagrams).
class ScriptedProbe final : public systems::LeafSystem {
 public:
  ScriptedProbe(Eigen::Vector2d xy, double center, double amplitude, double omega)
      : xy_(xy),
        center_(center),
        amplitude_(amplitude),
        omega_(omega),
        robot_state_(DeclareAbstractOutputPort<multibody::RobotState>(
            "robot_state",
            multibody::RobotState{Eigen::VectorXd::Zero(3), Eigen::VectorXd::Zero(3)},
            [this](const systems::Context& c, multibody::RobotState* out) {
              out->q = Position(c.get_time());
              out->v = Velocity(c.get_time());
            },
            {systems::DependencyTicket::time()})),
        dynamics_(DeclareAbstractOutputPort<multibody::RobotDynamics>(
            "dynamics", multibody::RobotDynamics(3),
            [this](const systems::Context& c, multibody::RobotDynamics* out) {
              out->mass_matrix.setIdentity();
              out->coriolis.setZero();
              out->gravity.setZero();
              out->tool_jacobian.setIdentity();
              out->tool_position = Position(c.get_time());
              out->tool_velocity = Velocity(c.get_time());
              out->tool_bias_acceleration.setZero();
            },
            {systems::DependencyTicket::time()})) {}
  const systems::OutputPortOf<multibody::RobotState>& get_robot_state_output_port() const {
    return robot_state_;
  }
  const systems::OutputPortOf<multibody::RobotDynamics>& get_dynamics_output_port() const {
    return dynamics_;
  }
  Eigen::Vector3d Position(double t) const {
    return {xy_.x(), xy_.y(), center_ + amplitude_ * std::cos(omega_ * t)};
  }
  Eigen::Vector3d Velocity(double t) const {
    return {0.0, 0.0, -amplitude_ * omega_ * std::sin(omega_ * t)};
  }

 private:
  Eigen::Vector2d xy_;
  double center_, amplitude_, omega_;
  systems::OutputPortOf<multibody::RobotState> robot_state_;
  systems::OutputPortOf<multibody::RobotDynamics> dynamics_;
};

/// A field whose points move with known motion: xᵢ(t) = xᵢ⁰ + a sin ωt (one amplitude vector a
/// for all points), with exact velocities and accelerations; rebuilt whenever time changes.
class MovingFieldSource final : public systems::LeafSystem {
 public:
  MovingFieldSource(Eigen::Matrix3Xd points, Eigen::Vector3d amplitude, double omega,
                    constraints::ImplicitFieldOptions options)
      : points_(std::move(points)),
        amplitude_(amplitude),
        omega_(omega),
        field_(DeclareAbstractOutputPort<constraints::ImplicitField>(
            "field", constraints::ImplicitField(constraints::PointCloud(), options),
            [this](const systems::Context& c, constraints::ImplicitField* out) {
              const double t = c.get_time();
              const Eigen::Index n = points_.cols();
              Eigen::Matrix3Xd x = points_.colwise() + amplitude_ * std::sin(omega_ * t);
              Eigen::Matrix3Xd v = (amplitude_ * omega_ * std::cos(omega_ * t)).replicate(1, n);
              Eigen::Matrix3Xd a =
                  (-amplitude_ * omega_ * omega_ * std::sin(omega_ * t)).replicate(1, n);
              constraints::PointCloud cloud(std::move(x), std::move(v), std::move(a));
              cloud.set_timestamp(t);
              out->Rebuild(std::move(cloud));
            },
            {systems::DependencyTicket::time()})) {}
  const systems::OutputPortOf<constraints::ImplicitField>& get_field_output_port() const {
    return field_;
  }

 private:
  Eigen::Matrix3Xd points_;
  Eigen::Vector3d amplitude_;
  double omega_;
  systems::OutputPortOf<constraints::ImplicitField> field_;
};

}  // namespace dac::control::test
