#pragma once
// Test support for the FRI loopback tests: a joint PD controller block, the reference simulation
// of the same sampled controller, and a runner for the diagram [FriRobot → JointPd → torque]
// against a KrcEmulator in a thread.

#include <Eigen/Core>

#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "dac/hardware/fri/fri_robot.h"
#include "dac/hardware/fri/krc_emulator.h"
#include "dac/systems/analysis/simulator.h"
#include "dac/systems/framework/diagram_builder.h"
#include "dac/systems/framework/leaf_system.h"
#include "dac/systems/multibody/robot_model.h"

namespace dac::hardware::testing {

inline multibody::RobotModel LoadLwr() {
  return multibody::RobotModel::FromUrdfFile(std::string(DAC_SOURCE_DIR) +
                                             "/systems/multibody/models/lwr4plus.urdf");
}

inline Eigen::VectorXd Vec7(std::initializer_list<double> v) {
  Eigen::VectorXd x(7);
  int i = 0;
  for (double e : v) x[i++] = e;
  return x;
}

/// Γ = Kp (q_des − q) − Kd q̇ + g, with g = dynamics.gravity (zero from FriRobot by default: the
/// KRC adds it; the model's g(q) for a simulated plant). Optionally NaN after nan_after s.
struct PdLaw {
  Eigen::VectorXd q_des, kp, kd;
  void Compute(const Eigen::VectorXd& q, const Eigen::VectorXd& v, const Eigen::VectorXd& g,
               Eigen::VectorXd* tau) const {
    *tau = kp.cwiseProduct(q_des - q) - kd.cwiseProduct(v) + g;
  }
};

/// A joint PD with gravity feed-forward: inputs "state" (vector[14]) and "dynamics"
/// (RobotDynamics), output "torque" (vector[7]); NaN on joint 3 from `nan_after` on (if ≥ 0).
class JointPd final : public systems::LeafSystem {
 public:
  explicit JointPd(PdLaw law, double nan_after = -1)
      : law_(std::move(law)),
        nan_after_(nan_after),
        state_(DeclareVectorInputPort("state", 14)),
        dynamics_(DeclareAbstractInputPort<multibody::RobotDynamics>("dynamics",
                                                                     multibody::RobotDynamics(7))),
        torque_(DeclareVectorOutputPort(
            "torque", 7,
            [this](const systems::Context& c, Eigen::VectorXd* out) {
              const Eigen::VectorXd& x = state_.Eval(c);
              law_.Compute(x.head(7), x.tail(7), dynamics_.Eval(c).gravity, out);
              if (nan_after_ >= 0 && c.get_time() >= nan_after_) (*out)[3] = std::nan("");
            },
            {systems::DependencyTicket::all_inputs(), systems::DependencyTicket::time()})) {}
  const systems::InputPortOf<Eigen::VectorXd>& get_state_input_port() const { return state_; }
  const systems::InputPortOf<multibody::RobotDynamics>& get_dynamics_input_port() const {
    return dynamics_;
  }
  const systems::OutputPortOf<Eigen::VectorXd>& get_torque_output_port() const { return torque_; }

 private:
  PdLaw law_;
  double nan_after_;
  systems::InputPortOf<Eigen::VectorXd> state_;
  systems::InputPortOf<multibody::RobotDynamics> dynamics_;
  systems::OutputPortOf<Eigen::VectorXd> torque_;
};

/// Gains for ω = 2π·f per joint from the mass matrix diagonal at q (critically damped, decoupled).
inline PdLaw MakeLaw(const multibody::RobotModel& model, const Eigen::VectorXd& q0,
                     const Eigen::VectorXd& q_des, double hz) {
  auto ws = model.MakeWorkspace();
  Eigen::MatrixXd a(7, 7);
  model.MassMatrix(ws, q0, a);
  const double w = 2 * M_PI * hz;
  PdLaw law{q_des, Eigen::VectorXd(7), Eigen::VectorXd(7)};
  for (int i = 0; i < 7; ++i) {
    law.kp[i] = a(i, i) * w * w;
    law.kd[i] = 2 * a(i, i) * w;
  }
  return law;
}

/// The same sampled controller on the simulated robot: Γ_k = PD(q_k, q̇_k) + g(q_k), held for one
/// cycle, A q̈ + b + g = Γ integrated with RK4 (substeps per cycle). q_k for k = 0..steps.
inline std::vector<Eigen::VectorXd> ReferenceTrajectory(const multibody::RobotModel& model,
                                                        const PdLaw& law, Eigen::VectorXd q,
                                                        double cycle, int steps, int substeps) {
  auto ws = model.MakeWorkspace();
  Eigen::VectorXd v = Eigen::VectorXd::Zero(7), g(7), tau(7), a1(7), a2(7), a3(7), a4(7);
  std::vector<Eigen::VectorXd> out;
  out.reserve(static_cast<std::size_t>(steps) + 1);
  const multibody::Vector6d w = multibody::Vector6d::Zero();
  for (int k = 0; k <= steps; ++k) {
    out.push_back(q);
    model.Gravity(ws, q, g);
    law.Compute(q, v, g, &tau);
    const double h = cycle / substeps;
    for (int s = 0; s < substeps; ++s) {
      model.ForwardDynamics(ws, q, v, tau, w, a1);
      const Eigen::VectorXd q2 = q + 0.5 * h * v, v2 = v + 0.5 * h * a1;
      model.ForwardDynamics(ws, q2, v2, tau, w, a2);
      const Eigen::VectorXd q3 = q + 0.5 * h * v2, v3 = v + 0.5 * h * a2;
      model.ForwardDynamics(ws, q3, v3, tau, w, a3);
      const Eigen::VectorXd q4 = q + h * v3, v4 = v + h * a3;
      model.ForwardDynamics(ws, q4, v4, tau, w, a4);
      q += (h / 6) * (v + 2 * v2 + 2 * v3 + v4);
      v += (h / 6) * (a1 + 2 * a2 + 2 * a3 + a4);
    }
  }
  return out;
}

/// One sample the PC saw (a fresh measurement).
struct PcSample {
  double krc_time = 0;
  FriInterfaceStatus status;
  Eigen::VectorXd q, tau;
};

struct LoopbackResult {
  std::vector<PcSample> pc;
  FriRobotMeasurement last;  ///< FriRobot's state at the end
  KrcEmulatorStats krc;
  std::vector<KrcSample> trajectory;
  double sim_time = 0;
  double wall_time = 0;
  std::string last_error;  ///< the PC session's last DecodeError::Message(), "" if none
};

/// A tolerant link for a loaded shared VM: the quality falls by 1 per miss and never below BAD,
/// so a stall of the host does not drop CMD (timing-driven drops are tested in krc_link_test).
inline KrcLinkConfig TolerantLink() {
  KrcLinkConfig l;
  l.quality_down = 1;
  l.quality_bad = 0;
  return l;
}

inline FriRobotConfig LoopbackRobotConfig(double cycle) {
  FriRobotConfig c;
  c.bind = Endpoint::Loopback(0);
  c.krc = Endpoint::Loopback(0);
  c.cycle = cycle;
  c.timeout_cycles = 0.5 / cycle;  // 0.5 s: a VM stall is not a KRC timeout
  c.receive_timeout = 0.1;
  c.startup_timeout = 3.0;
  return c;
}

/// Runs [FriRobot → JointPd → FriRobot.torque] with the Simulator against `krc_cfg` (its remote
/// is set to the FriRobot's port) in a thread, until the emulator returns and the PC has seen no
/// measurement for a cycle (or `max_sim_time`).
/// `stop(m, done)` ends the run (default: the emulator is done and this cycle had no measurement).
using StopWhen = std::function<bool(const FriRobotMeasurement&, bool krc_done)>;
inline LoopbackResult RunLoopback(const multibody::RobotModel& model, const FriRobotConfig& pc_cfg,
                                  KrcEmulatorConfig krc_cfg, const PdLaw& law,
                                  double nan_after = -1, StopWhen stop = {},
                                  double max_sim_time = 30) {
  if (!stop) stop = [](const FriRobotMeasurement& m, bool done) { return done && !m.status.fresh; };
  systems::DiagramBuilder b;
  auto* robot = b.AddNamedSystem<FriRobot>("robot", model, pc_cfg);
  auto* pd = b.AddNamedSystem<JointPd>("pd", law, nan_after);
  b.Connect(robot->get_state_output_port(), pd->get_state_input_port());
  b.Connect(robot->get_dynamics_output_port(), pd->get_dynamics_input_port());
  b.Connect(pd->get_torque_output_port(), robot->get_torque_input_port());
  b.FixInput(robot->get_tool_force_input_port(), Eigen::VectorXd(Eigen::Vector3d::Zero()));
  auto diagram = b.Build("fri_loopback");
  systems::Simulator sim(*diagram);
  sim.Initialize();  // binds the FriRobot's socket

  LoopbackResult res;
  krc_cfg.remote = robot->GetSession(sim.get_context()).local();
  KrcEmulator krc(model, krc_cfg);
  std::atomic<bool> done{false};
  std::thread thread([&] {
    krc.Run();
    done = true;
  });
  const auto& pd_ctx = pd->GetMyContextFromRoot(sim.get_context());
  sim.set_monitor([&](const systems::Context& root) {
    const FriRobotMeasurement& m = robot->GetMeasurement(root);
    if (m.status.fresh) {
      PcSample s;
      s.krc_time = m.status.krc_time;
      s.status = m.status;
      s.q = m.q;
      s.tau = pd->get_torque_output_port().Eval(pd_ctx);
      res.pc.push_back(std::move(s));
    }
    return stop(m, done) ? systems::MonitorResult::kTerminate : systems::MonitorResult::kContinue;
  });
  const auto t0 = std::chrono::steady_clock::now();
  try {
    sim.AdvanceTo(max_sim_time);
  } catch (...) {
    krc.Stop();
    thread.join();
    throw;
  }
  krc.Stop();
  thread.join();
  res.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  res.sim_time = sim.get_context().get_time();
  res.last = robot->GetMeasurement(sim.get_context());
  const auto& err = robot->GetSession(sim.get_context()).last_error();
  if (err) res.last_error = err->Message();
  res.krc = krc.stats();
  res.trajectory = krc.trajectory();
  return res;
}

}  // namespace dac::hardware::testing
