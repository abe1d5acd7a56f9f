// MultibodyPlant: ports, no feedthrough, outputs and derivatives against RobotModel, energy
// conservation/dissipation and work under the framework Simulator, gravity compensation, error
// reporting and allocation-free evaluation. This binary counts heap allocations
// (allocation_counter.h replaces operator new and malloc: a counter, not a mock).
#include "dac/systems/multibody/multibody_plant.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <string>

#include "allocation_counter.h"
#include "dac/systems/analysis/simulator.h"
#include "dac/systems/framework/diagram_builder.h"
#include "dac/systems/primitives/constant_vector_source.h"

namespace dac::multibody {
namespace {

using systems::Context;
using systems::DiagramBuilder;
using systems::Simulator;
using systems::SimulatorConfig;
using testing::HasSubstr;
using testing::ThrowsMessage;

const std::string kModels = std::string(DAC_SOURCE_DIR) + "/systems/multibody/models/";

RobotModel Lwr() { return RobotModel::FromUrdfFile(kModels + "lwr4plus.urdf"); }
RobotModel Planar3(const Eigen::Vector3d& gravity = Eigen::Vector3d(0, -9.81, 0)) {
  RobotModelOptions options;
  options.gravity = gravity;
  return RobotModel::FromUrdfFile(kModels + "planar3.urdf", options);
}

Eigen::VectorXd RandomVector(std::mt19937* rng, int n, double range) {
  std::uniform_real_distribution<double> d(-range, range);
  Eigen::VectorXd x(n);
  for (int i = 0; i < n; ++i) x[i] = d(*rng);
  return x;
}

/// Tight tolerances for the conservation checks: the non-stiff path (Adams + fixed point).
SimulatorConfig Accurate(double relative_tolerance = 1e-9) {
  SimulatorConfig config = systems::NonStiffConfig();
  config.relative_tolerance = relative_tolerance;
  config.absolute_tolerance = 1e-2 * relative_tolerance;
  config.reuse_step_size_after_reinit = false;
  config.progress_bar = false;
  return config;
}

/// Test block: Γ = g(q) from the plant's "dynamics" output (gravity compensation).
///   input "dynamics" (RobotDynamics), output "torque" (vector[n]), feedthrough.
class GravityCompensator final : public systems::LeafSystem {
 public:
  explicit GravityCompensator(int n)
      : dynamics_(DeclareAbstractInputPort<RobotDynamics>("dynamics", RobotDynamics(n))),
        torque_(DeclareVectorOutputPort("torque", n,
                                        [this](const Context& context, Eigen::VectorXd* out) {
                                          *out = dynamics_.Eval(context).gravity;
                                        },
                                        {systems::DependencyTicket::input(dynamics_)})) {}
  const systems::InputPortOf<RobotDynamics>& get_dynamics_input_port() const { return dynamics_; }
  const systems::OutputPortOf<Eigen::VectorXd>& get_torque_output_port() const { return torque_; }

 private:
  systems::InputPortOf<RobotDynamics> dynamics_;
  systems::OutputPortOf<Eigen::VectorXd> torque_;
};

/// A plant alone in a diagram with fixed torque (and optionally tool force) inputs.
struct PlantRig {
  std::unique_ptr<systems::Diagram> diagram;
  const MultibodyPlant* plant = nullptr;
};

PlantRig MakeRig(RobotModel model, const MultibodyPlantOptions& options,
                 const Eigen::VectorXd* torque, const Eigen::Vector3d* force = nullptr,
                 const std::string& name = "plant") {
  DiagramBuilder builder;
  PlantRig rig;
  rig.plant = builder.AddNamedSystem<MultibodyPlant>(name, std::move(model), options);
  if (torque != nullptr) builder.FixInput(rig.plant->get_torque_input_port(), *torque);
  builder.FixInput(rig.plant->get_tool_force_input_port(),
                   force != nullptr ? Eigen::VectorXd(*force) : Eigen::VectorXd::Zero(3));
  rig.diagram = builder.Build("rig");
  return rig;
}

double Energy(const MultibodyPlant& plant, const Context& root) {
  return plant.CalcKineticEnergy(root) + plant.CalcPotentialEnergy(root);
}

TEST(MultibodyPlant, PortsHaveTheAgreedNamesAndIndices) {
  const MultibodyPlant plant(Lwr());
  const int n = 7;
  ASSERT_EQ(plant.num_input_ports(), 2);
  ASSERT_EQ(plant.num_output_ports(), 6);
  EXPECT_EQ(plant.get_input_port(0).get_name(), "torque");
  EXPECT_EQ(plant.get_input_port(0).size(), n);
  EXPECT_EQ(plant.get_input_port(1).get_name(), "tool_force");
  EXPECT_EQ(plant.get_input_port(1).size(), 3);
  const char* names[] = {"state", "q", "v", "tool_position", "robot_state", "dynamics"};
  const int sizes[] = {2 * n, n, n, 3, -1, -1};
  for (int i = 0; i < 6; ++i) {
    EXPECT_EQ(plant.get_output_port(i).get_name(), names[i]);
    EXPECT_EQ(plant.get_output_port(i).size(), sizes[i]) << names[i];
  }
  EXPECT_TRUE(plant.get_robot_state_output_port()->type_info() == typeid(RobotState));
  EXPECT_TRUE(plant.get_dynamics_output_port()->type_info() == typeid(RobotDynamics));
  EXPECT_EQ(&plant.get_dynamics_output_port().port(), &plant.GetOutputPort("dynamics"));
  EXPECT_EQ(&plant.get_tool_force_input_port().port(), &plant.GetInputPort("tool_force"));
  EXPECT_EQ(plant.num_continuous_states(), 2 * n);
}

TEST(MultibodyPlant, HasNoDirectFeedthroughForAnyPortPair) {
  const MultibodyPlant plant(Lwr());
  for (int i = 0; i < plant.num_input_ports(); ++i)
    for (int o = 0; o < plant.num_output_ports(); ++o)
      EXPECT_FALSE(plant.HasDirectFeedthrough(i, o)) << "input " << i << " output " << o;
  EXPECT_FALSE(plant.HasAnyDirectFeedthrough());
}

TEST(MultibodyPlant, OutputsEqualRobotModelComputations) {
  const RobotModel model = Lwr();
  const MultibodyPlant plant(model);
  auto context = plant.CreateDefaultContext();
  RobotWorkspace ws = model.MakeWorkspace();
  std::mt19937 rng(7);
  for (int trial = 0; trial < 5; ++trial) {
    const Eigen::VectorXd q = RandomVector(&rng, 7, 2.0), v = RandomVector(&rng, 7, 1.5);
    plant.SetPositions(context.get(), q);
    plant.SetVelocities(context.get(), v);
    Eigen::VectorXd x(14);
    x << q, v;
    EXPECT_EQ(plant.get_state_output_port().Eval(*context), x);
    EXPECT_EQ(plant.get_positions_output_port().Eval(*context), q);
    EXPECT_EQ(plant.get_velocities_output_port().Eval(*context), v);
    const Eigen::Vector3d x_tool = model.StationPosition(ws, q, model.tool());
    EXPECT_TRUE(plant.get_tool_position_output_port().Eval(*context).isApprox(x_tool, 1e-14));
    const auto& rs = plant.get_robot_state_output_port().Eval(*context);
    EXPECT_EQ(rs.q, q);
    EXPECT_EQ(rs.v, v);
    RobotDynamics expected(7);
    model.ComputeDynamics(ws, q, v, expected);
    const auto& d = plant.get_dynamics_output_port().Eval(*context);
    EXPECT_TRUE(d.mass_matrix.isApprox(expected.mass_matrix, 1e-14));
    EXPECT_TRUE(d.coriolis.isApprox(expected.coriolis, 1e-14));
    EXPECT_TRUE(d.gravity.isApprox(expected.gravity, 1e-14));
    EXPECT_TRUE(d.tool_position.isApprox(expected.tool_position, 1e-14));
    EXPECT_TRUE(d.tool_velocity.isApprox(expected.tool_velocity, 1e-14));
    EXPECT_TRUE(d.tool_jacobian.isApprox(expected.tool_jacobian, 1e-14));
    EXPECT_TRUE(d.tool_bias_acceleration.isApprox(expected.tool_bias_acceleration, 1e-14));
    EXPECT_NEAR(plant.CalcKineticEnergy(*context), model.KineticEnergy(ws, q, v), 1e-12);
    EXPECT_NEAR(plant.CalcPotentialEnergy(*context), model.PotentialEnergy(ws, q), 1e-12);
  }
}

// A q̈ + b + g = Γ + Jᵀ f − D q̇ with the damping parameter, checked through RobotModel's separate
// operators (mass matrix, Coriolis, gravity, station Jacobian).
TEST(MultibodyPlant, DerivativesSatisfyTheEquationOfMotion) {
  const RobotModel model = Lwr();
  MultibodyPlantOptions options;
  options.joint_damping = Eigen::VectorXd::LinSpaced(7, 0.1, 0.7);
  const MultibodyPlant plant(model, options);
  auto context = plant.CreateDefaultContext();
  RobotWorkspace ws = model.MakeWorkspace();
  std::mt19937 rng(11);
  for (int trial = 0; trial < 5; ++trial) {
    const Eigen::VectorXd q = RandomVector(&rng, 7, 2.0), v = RandomVector(&rng, 7, 1.5);
    const Eigen::VectorXd tau = RandomVector(&rng, 7, 20.0);
    const Eigen::Vector3d f = RandomVector(&rng, 3, 30.0);
    plant.SetPositions(context.get(), q);
    plant.SetVelocities(context.get(), v);
    plant.get_torque_input_port().FixValue(context.get(), tau);
    plant.get_tool_force_input_port().FixValue(context.get(), Eigen::VectorXd(f));
    Eigen::VectorXd xdot(14);
    plant.CalcTimeDerivatives(*context, xdot);
    EXPECT_EQ(xdot.head(7), v);
    Eigen::MatrixXd a(7, 7), j(3, 7);
    Eigen::VectorXd b(7), g(7);
    model.MassMatrix(ws, q, a);
    model.Coriolis(ws, q, v, b);
    model.Gravity(ws, q, g);
    model.StationJacobian(ws, q, model.tool(), j);
    const Eigen::VectorXd residual =
        a * xdot.tail(7) + b + g - tau - j.transpose() * f + options.joint_damping.cwiseProduct(v);
    EXPECT_LT(residual.norm(), 1e-9 * (1 + tau.norm() + f.norm())) << residual.transpose();
  }
}

TEST(MultibodyPlant, JointDampingParameterOverridesTheModelAndCanBeChangedPerContext) {
  RobotModelOptions model_options;
  model_options.joint_damping = Eigen::VectorXd::Constant(7, 2.0);
  const RobotModel model = RobotModel::FromUrdfFile(kModels + "lwr4plus.urdf", model_options);
  const MultibodyPlant plant_default(model);
  auto c0 = plant_default.CreateDefaultContext();
  EXPECT_EQ(plant_default.GetJointDamping(*c0), model_options.joint_damping);

  MultibodyPlantOptions options;
  options.joint_damping = Eigen::VectorXd::Zero(7);
  const MultibodyPlant plant(model, options);
  auto context = plant.CreateDefaultContext();
  EXPECT_EQ(plant.GetJointDamping(*context), Eigen::VectorXd::Zero(7));
  const Eigen::VectorXd q = Eigen::VectorXd::LinSpaced(7, -0.5, 0.5);
  const Eigen::VectorXd v = Eigen::VectorXd::Constant(7, 0.4);
  plant.SetPositions(context.get(), q);
  plant.SetVelocities(context.get(), v);
  plant.get_torque_input_port().FixValue(context.get(), Eigen::VectorXd::Zero(7));
  RobotWorkspace ws = model.MakeWorkspace();
  Eigen::VectorXd expected(7), xdot(14);
  // D = 0 in the plant: ForwardDynamics with the model's D = 2 and +D q̇ in the torque.
  model.ForwardDynamics(ws, q, v, 2.0 * v, Vector6d::Zero(), expected);
  plant.CalcTimeDerivatives(*context, xdot);
  EXPECT_TRUE(xdot.tail(7).isApprox(expected, 1e-12));
  plant.SetJointDamping(context.get(), Eigen::VectorXd::Constant(7, 2.0));
  model.ForwardDynamics(ws, q, v, Eigen::VectorXd::Zero(7), Vector6d::Zero(), expected);
  plant.CalcTimeDerivatives(*context, xdot);
  EXPECT_TRUE(xdot.tail(7).isApprox(expected, 1e-12));
  EXPECT_THROW(plant.SetJointDamping(context.get(), Eigen::VectorXd::Constant(7, -1.0)),
               std::invalid_argument);
}

TEST(MultibodyPlant, HelpersAcceptTheRootOrTheOwnContext) {
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(7);
  PlantRig rig = MakeRig(Lwr(), {}, &zero);
  auto root = rig.diagram->CreateDefaultContext();
  const Eigen::VectorXd q = Eigen::VectorXd::LinSpaced(7, 0.1, 0.7);
  const Eigen::VectorXd v = Eigen::VectorXd::LinSpaced(7, -0.7, -0.1);
  rig.plant->SetPositions(root.get(), q);
  Context& own = rig.plant->GetMyMutableContextFromRoot(root.get());
  rig.plant->SetVelocities(&own, v);
  EXPECT_EQ(rig.plant->GetPositions(*root), q);
  EXPECT_EQ(rig.plant->GetVelocities(own), v);
  EXPECT_EQ(rig.plant->get_robot_state_output_port().Eval(own).v, v);
  EXPECT_THAT([&] { rig.plant->SetPositions(root.get(), Eigen::VectorXd::Zero(6)); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("SetPositions: q has size 6")));
  Eigen::VectorXd bad = v;
  bad[3] = std::numeric_limits<double>::infinity();
  EXPECT_THAT([&] { rig.plant->SetVelocities(&own, bad); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("v[3]")));
}

TEST(MultibodyPlant, OptionsSetTheInitialStateAndBadOptionsAreNamed) {
  MultibodyPlantOptions options;
  options.initial_positions = Eigen::VectorXd::LinSpaced(7, 0.1, 0.7);
  options.initial_velocities = Eigen::VectorXd::Constant(7, 0.2);
  const MultibodyPlant plant(Lwr(), options);
  auto context = plant.CreateDefaultContext();
  EXPECT_EQ(plant.GetPositions(*context), options.initial_positions);
  EXPECT_EQ(plant.GetVelocities(*context), options.initial_velocities);

  MultibodyPlantOptions wrong_size;
  wrong_size.initial_positions = Eigen::VectorXd::Zero(3);
  EXPECT_THAT([&] { MultibodyPlant p(Lwr(), wrong_size); },
              ThrowsMessage<std::invalid_argument>(
                  HasSubstr("options.initial_positions has size 3, model 'lwr4plus' has 7")));
  MultibodyPlantOptions negative;
  negative.joint_damping = Eigen::VectorXd::Constant(7, 0.1);
  negative.joint_damping[2] = -0.5;
  EXPECT_THAT([&] { MultibodyPlant p(Lwr(), negative); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("options.joint_damping[2]")));
}

// The passive plant (Γ = 0, f = 0, D = 0) conserves E = T + V over 10 s.
// The drift bound is relative to the largest kinetic energy reached, for a simulator relative
// tolerance `rtol`.
void ExpectEnergyConserved(RobotModel model, const Eigen::VectorXd& q0, const Eigen::VectorXd& v0,
                           double rtol, double relative_drift) {
  const int n = model.num_joints();
  MultibodyPlantOptions options;
  options.joint_damping = Eigen::VectorXd::Zero(n);
  options.initial_positions = q0;
  options.initial_velocities = v0;
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(n);
  PlantRig rig = MakeRig(std::move(model), options, &zero);
  Simulator simulator(*rig.diagram, nullptr, Accurate(rtol));
  const double e0 = Energy(*rig.plant, simulator.get_context());
  double max_drift = 0.0, max_kinetic = 0.0;
  simulator.set_monitor([&](const Context& root) {
    max_drift = std::max(max_drift, std::abs(Energy(*rig.plant, root) - e0));
    max_kinetic = std::max(max_kinetic, rig.plant->CalcKineticEnergy(root));
    return systems::MonitorResult::kContinue;
  });
  simulator.AdvanceTo(10.0);
  std::printf("%s, rtol %g: max |E - E0| = %.3g J, max kinetic energy %.3g J, %s\n",
              rig.plant->model().name().c_str(), rtol, max_drift, max_kinetic,
              simulator.get_statistics().ToString().c_str());
  EXPECT_GT(max_kinetic, 1.0);  // it really moved
  EXPECT_LT(max_drift, relative_drift * max_kinetic);
}

TEST(MultibodyPlant, PassiveLwrConservesEnergyOverTenSeconds) {
  Eigen::VectorXd q0(7), v0(7);
  q0 << 0.3, 0.9, -0.4, -1.2, 0.5, 0.8, 0.0;
  v0 << 0.5, -0.3, 0.8, 0.2, -0.6, 1.0, 1.5;
  ExpectEnergyConserved(Lwr(), q0, v0, 1e-9, 1e-6);
  ExpectEnergyConserved(Lwr(), q0, v0, 1e-4, 1e-1);  // NonStiffConfig's tolerance
}

TEST(MultibodyPlant, PassivePlanar3ConservesEnergyOverTenSeconds) {
  const Eigen::Vector3d q0(0.3, 0.8, -0.5), v0(1, -1, 2);
  ExpectEnergyConserved(Planar3(), q0, v0, 1e-9, 1e-6);
  ExpectEnergyConserved(Planar3(), q0, v0, 1e-4, 1e-1);
}

// Same passive LWR run with the stiff path (BDF + Newton): the two integrators agree.
TEST(MultibodyPlant, AdamsFixedPointAndBdfNewtonAgree) {
  MultibodyPlantOptions options;
  options.initial_positions = Eigen::VectorXd::LinSpaced(7, -0.6, 0.9);
  options.initial_velocities = Eigen::VectorXd::Constant(7, 0.3);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(7);
  Eigen::VectorXd finals[2];
  for (int k = 0; k < 2; ++k) {
    PlantRig rig = MakeRig(Lwr(), options, &zero);
    SimulatorConfig config = Accurate();
    if (k == 1) {
      config.integrator = systems::IntegratorScheme::kCvodeBdf;
      config.nonlinear_solver = systems::NonlinearSolverType::kNewton;
    }
    Simulator simulator(*rig.diagram, nullptr, config);
    simulator.AdvanceTo(1.0);
    finals[k] = rig.plant->get_state_output_port().Eval(
        rig.plant->GetMyContextFromRoot(simulator.get_context()));
    std::printf("%s: %s\n", k == 0 ? "Adams+fixed point" : "BDF+Newton",
                simulator.get_statistics().ToString().c_str());
  }
  EXPECT_LT((finals[0] - finals[1]).lpNorm<Eigen::Infinity>(),
            1e-5 * (1 + finals[1].lpNorm<Eigen::Infinity>()))
      << finals[0].transpose() << "\n"
      << finals[1].transpose();
}

// Γ = g(q) fed back from the "dynamics" output (no algebraic loop: the plant has no
// feedthrough) holds the LWR still wherever it starts at rest.
TEST(MultibodyPlant, GravityCompensationHoldsTheLwrStill) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 3; ++trial) {
    MultibodyPlantOptions options;
    options.initial_positions = RandomVector(&rng, 7, 2.0);
    DiagramBuilder builder;
    auto* plant = builder.AddNamedSystem<MultibodyPlant>("plant", Lwr(), options);
    auto* compensator = builder.AddNamedSystem<GravityCompensator>("compensator", 7);
    builder.Connect(plant->get_dynamics_output_port(), compensator->get_dynamics_input_port());
    builder.Connect(compensator->get_torque_output_port(), plant->get_torque_input_port());
    builder.FixInput(plant->get_tool_force_input_port(), Eigen::VectorXd::Zero(3));
    auto diagram = builder.Build("held");
    SimulatorConfig config = systems::NonStiffConfig();
    config.progress_bar = false;
    Simulator simulator(*diagram, nullptr, config);
    simulator.AdvanceTo(1.0);
    const Eigen::VectorXd q = plant->GetPositions(simulator.get_context());
    EXPECT_LT((q - options.initial_positions).lpNorm<Eigen::Infinity>(), 1e-12);
    EXPECT_LT(plant->GetVelocities(simulator.get_context()).lpNorm<Eigen::Infinity>(), 1e-12);

    // Without compensation it falls: the test above is not vacuous.
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(7);
    PlantRig rig = MakeRig(Lwr(), options, &zero);
    Simulator falling(*rig.diagram, nullptr, config);
    falling.AdvanceTo(0.1);
    EXPECT_GT((rig.plant->GetPositions(falling.get_context()) - options.initial_positions).norm(),
              1e-3);
  }
}

// With D > 0 and no input, dE/dt = −q̇ᵀ D q̇ ≤ 0: E decreases monotonically, by ∫ q̇ᵀ D q̇ dt.
TEST(MultibodyPlant, JointDampingDissipatesEnergyMonotonically) {
  MultibodyPlantOptions options;
  options.joint_damping = Eigen::VectorXd::Constant(7, 0.5);
  options.initial_positions = Eigen::VectorXd::LinSpaced(7, -0.8, 0.8);
  options.initial_velocities = Eigen::VectorXd::LinSpaced(7, 1.0, -1.0);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(7);
  PlantRig rig = MakeRig(Lwr(), options, &zero);
  Simulator simulator(*rig.diagram, nullptr, Accurate(1e-7));
  const double e0 = Energy(*rig.plant, simulator.get_context());
  double last_e = e0, last_t = 0.0, max_rise = 0.0, dissipated = 0.0;
  Eigen::VectorXd v_last = options.initial_velocities;
  auto power = [&](const Eigen::VectorXd& v) {
    return v.dot(options.joint_damping.cwiseProduct(v));
  };
  simulator.set_monitor([&](const Context& root) {
    const double e = Energy(*rig.plant, root);
    const Eigen::VectorXd v = rig.plant->GetVelocities(root);
    max_rise = std::max(max_rise, e - last_e);
    dissipated += 0.5 * (root.get_time() - last_t) * (power(v) + power(v_last));  // trapezoid
    last_e = e;
    last_t = root.get_time();
    v_last = v;
    return systems::MonitorResult::kContinue;
  });
  simulator.AdvanceTo(2.0);
  std::printf("E0 = %.6g J, E(2 s) = %.6g J, dissipated %.6g J, max rise %.3g J, %s\n", e0, last_e,
              dissipated, max_rise, simulator.get_statistics().ToString().c_str());
  EXPECT_LT(max_rise, 1e-8);
  EXPECT_GT(e0 - last_e, 0.5);
  EXPECT_NEAR(e0 - last_e, dissipated, 1e-3 * dissipated);
}

// A constant tool force f on the planar arm does work f · Δx_tool = ΔE (no torque, no damping).
TEST(MultibodyPlant, ConstantToolForceDoesWorkEqualToTheEnergyChange) {
  MultibodyPlantOptions options;
  options.initial_positions = Eigen::Vector3d(0.3, 0.8, -0.5);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(3);
  const Eigen::Vector3d f(3.0, -2.0, 0.0);
  PlantRig rig = MakeRig(Planar3(), options, &zero, &f);
  Simulator simulator(*rig.diagram, nullptr, Accurate());
  const Context& own = rig.plant->GetMyContextFromRoot(simulator.get_context());
  const double e0 = Energy(*rig.plant, own);
  const Eigen::Vector3d x0 = rig.plant->get_tool_position_output_port().Eval(own);
  simulator.AdvanceTo(2.0);
  const double e1 = Energy(*rig.plant, own);
  const Eigen::Vector3d x1 = rig.plant->get_tool_position_output_port().Eval(own);
  const double work = f.dot(x1 - x0);  // ∫ f · ẋ dt for constant f
  std::printf("ΔE = %.9g J, f·Δx = %.9g J\n", e1 - e0, work);
  EXPECT_GT(std::abs(work), 0.1);
  EXPECT_NEAR(e1 - e0, work, 1e-6 * (1 + std::abs(work)));
}

// Without gravity, from rest: the tool starts to move along Λ⁻¹ f = J A⁻¹ Jᵀ f, which has a
// positive component along f (A⁻¹ is positive definite): the hand pushes the tool its way.
TEST(MultibodyPlant, ToolForcePushesTheToolInItsDirection) {
  const RobotModel model = Planar3(Eigen::Vector3d::Zero());
  MultibodyPlantOptions options;
  options.initial_positions = Eigen::Vector3d(0.3, 0.8, -0.5);
  RobotWorkspace ws = model.MakeWorkspace();
  RobotDynamics d(3);
  model.ComputeDynamics(ws, options.initial_positions, Eigen::VectorXd::Zero(3), d);
  const Eigen::MatrixXd mobility =
      d.tool_jacobian * d.mass_matrix.inverse() * d.tool_jacobian.transpose();
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(3);
  for (const Eigen::Vector3d& f :
       {Eigen::Vector3d(5, 0, 0), Eigen::Vector3d(0, -5, 0), Eigen::Vector3d(-3, 4, 0)}) {
    PlantRig rig = MakeRig(model, options, &zero, &f);
    Simulator simulator(*rig.diagram, nullptr, Accurate());
    const Context& own = rig.plant->GetMyContextFromRoot(simulator.get_context());
    const Eigen::Vector3d x0 = rig.plant->get_tool_position_output_port().Eval(own);
    simulator.AdvanceTo(0.01);
    const Eigen::Vector3d dx = rig.plant->get_tool_position_output_port().Eval(own) - x0;
    EXPECT_GT(f.dot(dx), 0.0);
    const Eigen::Vector3d predicted = 0.5 * 0.01 * 0.01 * mobility * f;  // ½ ẍ t²
    EXPECT_LT((dx - predicted).norm(), 2e-2 * predicted.norm()) << dx.transpose();
  }
}

TEST(MultibodyPlant, NonFiniteTorqueIsASimulationErrorNamingThePlant) {
  for (int which = 0; which < 2; ++which) {
    Eigen::VectorXd torque = Eigen::VectorXd::Zero(7);
    Eigen::Vector3d force = Eigen::Vector3d::Zero();
    if (which == 0) torque[4] = std::numeric_limits<double>::quiet_NaN();
    if (which == 1) force[1] = std::numeric_limits<double>::infinity();
    PlantRig rig = MakeRig(Lwr(), {}, &torque, &force, "lwr_plant");
    SimulatorConfig config = systems::NonStiffConfig();
    config.progress_bar = false;
    Simulator simulator(*rig.diagram, nullptr, config);
    EXPECT_THAT([&] { simulator.AdvanceTo(0.1); },
                ThrowsMessage<systems::SimulationError>(HasSubstr(
                    "system 'lwr_plant' returned a non-finite time derivative (xdot[7]")));
  }
}

TEST(MultibodyPlant, UnconnectedTorqueThrowsWhenDerivativesAreEvaluated) {
  const MultibodyPlant plant(Lwr());
  auto context = plant.CreateDefaultContext();
  Eigen::VectorXd xdot(14);
  EXPECT_THROW(plant.CalcTimeDerivatives(*context, xdot), std::exception);
  // The tool force is optional (zero when unconnected).
  plant.get_torque_input_port().FixValue(context.get(), Eigen::VectorXd::Zero(7));
  EXPECT_NO_THROW(plant.CalcTimeDerivatives(*context, xdot));
}

// Each context (and each clone) gets its own workspace: interleaved evaluations stay correct.
TEST(MultibodyPlant, ContextsDoNotShareWorkspaces) {
  const RobotModel model = Lwr();
  const MultibodyPlant plant(model);
  auto a = plant.CreateDefaultContext();
  plant.SetPositions(a.get(), Eigen::VectorXd::Constant(7, 0.4));
  auto b = a->Clone();
  plant.SetPositions(b.get(), Eigen::VectorXd::Constant(7, -0.4));
  RobotWorkspace ws = model.MakeWorkspace();
  for (int k = 0; k < 3; ++k) {
    for (Context* c : {a.get(), b.get()}) {
      const Eigen::VectorXd q = plant.GetPositions(*c);
      EXPECT_TRUE(plant.get_tool_position_output_port().Eval(*c).isApprox(
          model.StationPosition(ws, q, model.tool()), 1e-14));
      c->get_mutable_continuous_state()[0] += 0.01;
    }
  }
}

TEST(MultibodyPlant, DerivativesAndOutputsAllocateNothingAfterWarmUp) {
  const MultibodyPlant plant(Lwr());
  auto context = plant.CreateDefaultContext();
  plant.get_torque_input_port().FixValue(context.get(), Eigen::VectorXd::Constant(7, 1.0));
  plant.get_tool_force_input_port().FixValue(context.get(), Eigen::VectorXd::Constant(3, 2.0));
  Eigen::VectorXd xdot(14);
  double sink = 0.0;
  auto evaluate_all = [&](int k) {
    auto x = context->get_mutable_continuous_state();
    x.setConstant(0.01 * k);
    plant.CalcTimeDerivatives(*context, xdot);
    sink += xdot[13];
    for (int o = 0; o < 4; ++o) sink += plant.get_output_port(o).Eval(*context)[0];
    sink += plant.get_robot_state_output_port().Eval(*context).q[0];
    sink += plant.get_dynamics_output_port().Eval(*context).mass_matrix(6, 6);
    sink += plant.CalcKineticEnergy(*context) + plant.CalcPotentialEnergy(*context);
  };
  evaluate_all(0);  // warm-up
  const long allocations = test::CountAllocations([&] {
    for (int k = 1; k <= 200; ++k) evaluate_all(k);
  });
  EXPECT_EQ(allocations, 0);
  EXPECT_TRUE(std::isfinite(sink));
  // The counter sees allocations in the library (guards against a counter that sees nothing).
  EXPECT_GT(test::CountAllocations([&] { auto c = plant.CreateDefaultContext(); }), 10);
}

TEST(MultibodyPlant, SimulatorStepsAllocateNothingAfterWarmUp) {
  DiagramBuilder builder;
  MultibodyPlantOptions options;
  options.initial_positions = Eigen::VectorXd::LinSpaced(7, -0.5, 0.5);
  auto* plant = builder.AddNamedSystem<MultibodyPlant>("plant", Lwr(), options);
  auto* compensator = builder.AddNamedSystem<GravityCompensator>("compensator", 7);
  builder.Connect(plant->get_dynamics_output_port(), compensator->get_dynamics_input_port());
  builder.Connect(compensator->get_torque_output_port(), plant->get_torque_input_port());
  builder.FixInput(plant->get_tool_force_input_port(), Eigen::VectorXd::Constant(3, 1.0));
  auto diagram = builder.Build("loop");
  SimulatorConfig config = systems::NonStiffConfig();
  config.progress_bar = false;
  Simulator simulator(*diagram, nullptr, config);
  simulator.AdvanceTo(0.05);
  const int64_t steps_before = simulator.get_statistics().steps;
  const long allocations = test::CountAllocations([&] { simulator.AdvanceTo(0.5); });
  EXPECT_GT(simulator.get_statistics().steps - steps_before, 10);
  EXPECT_EQ(allocations, 0);
}

// A point mass on its joint's axis: valid URDF physics, but that joint moves no inertia, so A is
// singular. The plant must not return garbage: its derivative is NaN, and the Simulator stops
// with a SimulationError naming the plant and the time.
TEST(MultibodyPlant, ASingularMassMatrixStopsTheSimulationNamingThePlant) {
  constexpr const char* kOnAxis = R"(<?xml version="1.0"?>
<robot name="on_axis">
  <link name="base"/>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="arm"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <link name="arm">
    <inertial><mass value="1"/><inertia ixx="0" iyy="0" izz="0" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
</robot>)";
  const RobotModel model = RobotModel::FromUrdfString(kOnAxis, {}, "on_axis.urdf");
  DiagramBuilder builder;
  auto* plant = builder.AddNamedSystem<MultibodyPlant>("arm_plant", model);
  builder.FixInput(plant->get_torque_input_port(), Eigen::VectorXd::Ones(1));
  builder.FixInput(plant->get_tool_force_input_port(), Eigen::VectorXd::Zero(3));
  auto diagram = builder.Build("d");
  auto context = diagram->CreateDefaultContext();
  Eigen::VectorXd xdot(2);
  diagram->CalcTimeDerivatives(*context, xdot);
  EXPECT_TRUE(std::isnan(xdot[1]));
  Simulator simulator(*diagram, std::move(context));
  EXPECT_THAT([&] { simulator.AdvanceTo(0.01); },
              ThrowsMessage<systems::SimulationError>(HasSubstr("'arm_plant'")));
}

}  // namespace
}  // namespace dac::multibody
