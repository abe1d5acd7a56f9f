// SimbodyPlant: the link-order guard (this binary links SUNDIALS and Simbody), MultibodyPlant's
// ports, its derivatives and outputs against MultibodyPlant's at random states, torques and hand
// forces on the LWR and the planar models, the dynamics_model and gravity options, energy under the
// Simulator, and error reporting.
#include "dac/systems/multibody/simbody/simbody_plant.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include <dlfcn.h>
#include <nvector/nvector_serial.h>

#include "dac/systems/analysis/simulator.h"
#include "dac/systems/framework/diagram_builder.h"
#include "dac/systems/multibody/multibody_plant.h"

namespace dac::simbody {
namespace {

using multibody::MultibodyPlant;
using multibody::MultibodyPlantOptions;
using multibody::RobotDynamics;
using multibody::RobotModel;
using multibody::RobotModelOptions;
using multibody::RobotState;
using multibody::RobotWorkspace;
using systems::Context;
using systems::DiagramBuilder;
using systems::Simulator;
using systems::SimulatorConfig;
using testing::HasSubstr;
using testing::ThrowsMessage;

const std::string kModels = std::string(DAC_SOURCE_DIR) + "/systems/multibody/models/";

RobotModel Lwr(const RobotModelOptions& options = {}) {
  return RobotModel::FromUrdfFile(kModels + "lwr4plus.urdf", options);
}

// A random vector with entries uniform in [-scale, scale] (rapidcheck, 1e-5 resolution).
Eigen::VectorXd GenVector(int n, double scale) {
  Eigen::VectorXd x(n);
  for (int i = 0; i < n; ++i) x[i] = *rc::gen::inRange(-100000, 100001) * 1e-5 * scale;
  return x;
}

// This binary links Simbody (whose libSimTKmath exports old copies of SUNDIALS' N_V* symbols)
// and the CVODE simulator: the N_Vector operations must be SUNDIALS' own (systems/README.md), else
// CVODE crashes inside N_VScaleAddMulti.
TEST(SimbodyPlant, LinkOrderGivesSundialsItsOwnNVectorSymbols) {
  Dl_info info;
  ASSERT_NE(dladdr(reinterpret_cast<void*>(&N_VLinearSum_Serial), &info), 0);
  EXPECT_THAT(std::string(info.dli_fname), HasSubstr("sundials"));
  void* n_vlinear_sum = dlsym(RTLD_DEFAULT, "N_VLinearSum");
  ASSERT_NE(n_vlinear_sum, nullptr);
  ASSERT_NE(dladdr(n_vlinear_sum, &info), 0);
  EXPECT_THAT(std::string(info.dli_fname), HasSubstr("sundials"));
}

TEST(SimbodyPlant, HasExactlyTheMultibodyPlantsPorts) {
  const RobotModel model = Lwr();
  const SimbodyPlant plant(model);
  const MultibodyPlant reference(model);
  ASSERT_EQ(plant.num_input_ports(), reference.num_input_ports());
  ASSERT_EQ(plant.num_output_ports(), reference.num_output_ports());
  for (int i = 0; i < reference.num_input_ports(); ++i) {
    EXPECT_EQ(plant.get_input_port(i).get_name(), reference.get_input_port(i).get_name());
    EXPECT_EQ(plant.get_input_port(i).size(), reference.get_input_port(i).size());
    EXPECT_TRUE(plant.get_input_port(i).type_info() == reference.get_input_port(i).type_info());
  }
  for (int i = 0; i < reference.num_output_ports(); ++i) {
    const std::string& name = reference.get_output_port(i).get_name();
    EXPECT_EQ(plant.get_output_port(i).get_name(), name);
    EXPECT_EQ(plant.get_output_port(i).size(), reference.get_output_port(i).size()) << name;
    EXPECT_TRUE(plant.get_output_port(i).type_info() == reference.get_output_port(i).type_info())
        << name;
  }
  EXPECT_EQ(plant.num_continuous_states(), reference.num_continuous_states());
  EXPECT_EQ(plant.num_joints(), 7);
  EXPECT_FALSE(plant.gravity_compensated_by_robot());
  EXPECT_EQ(&plant.get_dynamics_output_port().port(), &plant.GetOutputPort("dynamics"));
  for (int i = 0; i < plant.num_input_ports(); ++i)
    for (int o = 0; o < plant.num_output_ports(); ++o)
      EXPECT_FALSE(plant.HasDirectFeedthrough(i, o)) << "input " << i << " output " << o;
}

// One of the shipped models, with random damping, armature and tool point.
struct Case {
  RobotModel model;
  Eigen::VectorXd damping;
};

Case GenCase() {
  const int which = *rc::gen::inRange(0, 3);
  const char* files[] = {"lwr4plus.urdf", "planar2.urdf", "planar3.urdf"};
  const int joints[] = {7, 2, 3};
  const int n = joints[which];
  RobotModelOptions options;
  if (which != 0) options.gravity = Eigen::Vector3d(0, -9.81, 0);
  if (*rc::gen::arbitrary<bool>()) options.armature = GenVector(n, 0.3).cwiseAbs();
  options.tool_point = GenVector(3, 0.05);
  return Case{RobotModel::FromUrdfFile(kModels + files[which], options),
              GenVector(n, 1.0).cwiseAbs()};
}

// The property the plant is for: at any state, torque and hand force its derivative (Simbody's
// forward dynamics) is MultibodyPlant's (RobotModel's recursions), and so are its outputs.
RC_GTEST_PROP(SimbodyPlant, DerivativesAndOutputsEqualMultibodyPlants, ()) {
  const Case c = GenCase();
  const int n = c.model.num_joints();
  SimbodyPlantOptions options;
  options.joint_damping = c.damping;
  MultibodyPlantOptions reference_options;
  reference_options.joint_damping = c.damping;
  const SimbodyPlant plant(c.model, options);
  const MultibodyPlant reference(c.model, reference_options);
  auto context = plant.CreateDefaultContext();
  auto reference_context = reference.CreateDefaultContext();
  const Eigen::VectorXd q = GenVector(n, M_PI), v = GenVector(n, 2.0), tau = GenVector(n, 20.0);
  const Eigen::VectorXd f = GenVector(3, 30.0);
  plant.SetPositions(context.get(), q);
  plant.SetVelocities(context.get(), v);
  plant.get_torque_input_port().FixValue(context.get(), tau);
  plant.get_tool_force_input_port().FixValue(context.get(), f);
  reference.SetPositions(reference_context.get(), q);
  reference.SetVelocities(reference_context.get(), v);
  reference.get_torque_input_port().FixValue(reference_context.get(), tau);
  reference.get_tool_force_input_port().FixValue(reference_context.get(), f);

  Eigen::VectorXd xdot(2 * n), xdot_reference(2 * n);
  plant.CalcTimeDerivatives(*context, xdot);
  reference.CalcTimeDerivatives(*reference_context, xdot_reference);
  RC_ASSERT(xdot.head(n) == v);
  const double scale = 1.0 + xdot_reference.tail(n).cwiseAbs().maxCoeff();
  RC_ASSERT((xdot - xdot_reference).cwiseAbs().maxCoeff() < 1e-8 * scale);

  RC_ASSERT(plant.get_state_output_port().Eval(*context) ==
            reference.get_state_output_port().Eval(*reference_context));
  RC_ASSERT((plant.get_tool_position_output_port().Eval(*context) -
             reference.get_tool_position_output_port().Eval(*reference_context))
                .norm() < 1e-13);
  const RobotState& rs = plant.get_robot_state_output_port().Eval(*context);
  RC_ASSERT(rs.q == q && rs.v == v);
  const RobotDynamics& d = plant.get_dynamics_output_port().Eval(*context);
  const RobotDynamics& e = reference.get_dynamics_output_port().Eval(*reference_context);
  RC_ASSERT((d.mass_matrix - e.mass_matrix).cwiseAbs().maxCoeff() < 1e-12);
  RC_ASSERT((d.coriolis - e.coriolis).cwiseAbs().maxCoeff() < 1e-11);
  RC_ASSERT((d.gravity - e.gravity).cwiseAbs().maxCoeff() < 1e-11);
  RC_ASSERT((d.tool_position - e.tool_position).norm() < 1e-13);
  RC_ASSERT((d.tool_velocity - e.tool_velocity).norm() < 1e-12);
  RC_ASSERT((d.tool_jacobian - e.tool_jacobian).cwiseAbs().maxCoeff() < 1e-13);
  RC_ASSERT((d.tool_bias_acceleration - e.tool_bias_acceleration).norm() < 1e-11);
  RC_ASSERT(std::abs(plant.CalcKineticEnergy(*context) -
                     reference.CalcKineticEnergy(*reference_context)) < 1e-10);
  RC_ASSERT(std::abs(plant.CalcPotentialEnergy(*context) -
                     reference.CalcPotentialEnergy(*reference_context)) < 1e-10);
}

// The model-mismatch set-up: the plant's world has no gravity, its "dynamics" is the
// controller's model (with gravity). The motion follows the plant's world, "dynamics" the model.
TEST(SimbodyPlant, DynamicsModelIsReportedWhileTheMotionIsSimbodys) {
  const RobotModel controller_model = Lwr();
  SimbodyPlantOptions options;
  options.gravity = Eigen::Vector3d::Zero();
  options.dynamics_model = controller_model;
  const SimbodyPlant plant(controller_model, options);
  EXPECT_TRUE(plant.reports_dynamics_model());
  EXPECT_FALSE(SimbodyPlant(controller_model).reports_dynamics_model());
  EXPECT_EQ(plant.simbody_model().gravity(), Eigen::Vector3d::Zero());
  auto context = plant.CreateDefaultContext();
  const Eigen::VectorXd q = Eigen::VectorXd::LinSpaced(7, -0.8, 1.1);
  const Eigen::VectorXd v = Eigen::VectorXd::LinSpaced(7, 0.5, -0.3);
  plant.SetPositions(context.get(), q);
  plant.SetVelocities(context.get(), v);
  plant.get_torque_input_port().FixValue(context.get(), Eigen::VectorXd::Zero(7));
  plant.get_tool_force_input_port().FixValue(context.get(), Eigen::VectorXd::Zero(3));
  RobotWorkspace ws = controller_model.MakeWorkspace();
  RobotDynamics expected(7);
  controller_model.ComputeDynamics(ws, q, v, expected);
  const RobotDynamics& d = plant.get_dynamics_output_port().Eval(*context);
  EXPECT_EQ(d.mass_matrix, expected.mass_matrix);
  EXPECT_EQ(d.gravity, expected.gravity);  // the model's g, although the world has none
  EXPECT_GT(d.gravity.norm(), 1.0);
  EXPECT_EQ(d.tool_jacobian, expected.tool_jacobian);
  // Weightless: at rest with no torque nothing moves; with q̇ only the Coriolis terms act.
  plant.SetVelocities(context.get(), Eigen::VectorXd::Zero(7));
  Eigen::VectorXd xdot(14);
  plant.CalcTimeDerivatives(*context, xdot);
  EXPECT_LT(xdot.cwiseAbs().maxCoeff(), 1e-14);
  EXPECT_EQ(plant.CalcPotentialEnergy(*context), 0.0);
}

TEST(SimbodyPlant, OptionsSetTheInitialStateAndDampingAndBadOptionsAreNamed) {
  SimbodyPlantOptions options;
  options.initial_positions = Eigen::VectorXd::LinSpaced(7, 0.1, 0.7);
  options.initial_velocities = Eigen::VectorXd::Constant(7, -0.2);
  options.joint_damping = Eigen::VectorXd::Constant(7, 0.5);
  const SimbodyPlant plant(Lwr(), options);
  auto context = plant.CreateDefaultContext();
  EXPECT_EQ(plant.GetPositions(*context), options.initial_positions);
  EXPECT_EQ(plant.GetVelocities(*context), options.initial_velocities);
  EXPECT_EQ(plant.GetJointDamping(*context), options.joint_damping);
  plant.SetJointDamping(context.get(), Eigen::VectorXd::Constant(7, 1.5));
  EXPECT_EQ(plant.GetJointDamping(*context), Eigen::VectorXd::Constant(7, 1.5));

  const RobotModel model = Lwr();
  auto rejects = [&](const SimbodyPlantOptions& bad, const std::string& what) {
    EXPECT_THAT([&] { SimbodyPlant unused(model, bad); },
                ThrowsMessage<std::invalid_argument>(HasSubstr(what)));
  };
  SimbodyPlantOptions bad;
  bad.joint_damping = Eigen::VectorXd::Constant(6, 0.1);
  rejects(bad, "SimbodyPlant: options.joint_damping has size 6, model 'lwr4plus' has 7 joints");
  bad = {};
  bad.initial_positions = Eigen::VectorXd::Zero(7);
  bad.initial_positions[3] = std::nan("");
  rejects(bad, "options.initial_positions[3]");
  bad = {};
  bad.gravity = Eigen::Vector3d(0, std::numeric_limits<double>::infinity(), 0);
  rejects(bad, "options.gravity is not finite");
  bad = {};
  RobotModelOptions planar;
  planar.gravity = Eigen::Vector3d(0, -9.81, 0);
  bad.dynamics_model = RobotModel::FromUrdfFile(kModels + "planar3.urdf", planar);
  rejects(bad, "options.dynamics_model 'planar3' has 3 joints, model 'lwr4plus' has 7");
  EXPECT_THAT([&] { plant.SetPositions(context.get(), Eigen::VectorXd::Zero(6)); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("SetPositions: q has size 6")));
}

// The passive LWR under the Simulator (CVODE Adams, tight tolerances): Simbody's energy is
// conserved, so the plant integrates Simbody's dynamics.
TEST(SimbodyPlant, PassiveLwrConservesEnergyUnderTheSimulator) {
  SimbodyPlantOptions options;
  options.initial_positions.resize(7);
  options.initial_positions << 0.3, 0.9, -0.4, -1.2, 0.5, 0.8, 0.0;
  options.initial_velocities.resize(7);
  options.initial_velocities << 0.5, -0.3, 0.8, 0.2, -0.6, 1.0, 1.5;
  DiagramBuilder builder;
  auto* plant = builder.AddNamedSystem<SimbodyPlant>("plant", Lwr(), options);
  builder.FixInput(plant->get_torque_input_port(), Eigen::VectorXd::Zero(7));
  builder.FixInput(plant->get_tool_force_input_port(), Eigen::VectorXd::Zero(3));
  auto diagram = builder.Build("rig");
  SimulatorConfig config = systems::NonStiffConfig();
  config.relative_tolerance = 1e-9;
  config.absolute_tolerance = 1e-11;
  config.reuse_step_size_after_reinit = false;
  config.progress_bar = false;
  Simulator simulator(*diagram, nullptr, config);
  simulator.Initialize();
  const Context& root = simulator.get_context();
  const double e0 = plant->CalcKineticEnergy(root) + plant->CalcPotentialEnergy(root);
  double max_drift = 0.0, max_kinetic = 0.0;
  for (int k = 1; k <= 20; ++k) {
    simulator.AdvanceTo(0.1 * k);
    const double kinetic = plant->CalcKineticEnergy(root);
    max_kinetic = std::max(max_kinetic, kinetic);
    max_drift = std::max(max_drift, std::abs(kinetic + plant->CalcPotentialEnergy(root) - e0));
  }
  EXPECT_GT(max_kinetic, 1.0);  // it really moved
  EXPECT_LT(max_drift, 1e-6 * max_kinetic);
}

TEST(SimbodyPlant, NonFiniteTorqueIsASimulationErrorNamingThePlant) {
  for (int which = 0; which < 2; ++which) {
    Eigen::VectorXd torque = Eigen::VectorXd::Zero(7);
    Eigen::VectorXd force = Eigen::VectorXd::Zero(3);
    if (which == 0) torque[4] = std::numeric_limits<double>::quiet_NaN();
    if (which == 1) force[1] = std::numeric_limits<double>::infinity();
    DiagramBuilder builder;
    auto* plant = builder.AddNamedSystem<SimbodyPlant>("simbody_plant", Lwr());
    builder.FixInput(plant->get_torque_input_port(), torque);
    builder.FixInput(plant->get_tool_force_input_port(), force);
    auto diagram = builder.Build("rig");
    SimulatorConfig config = systems::NonStiffConfig();
    config.progress_bar = false;
    Simulator simulator(*diagram, nullptr, config);
    EXPECT_THAT([&] { simulator.AdvanceTo(0.1); },
                ThrowsMessage<systems::SimulationError>(HasSubstr(
                    "system 'simbody_plant' returned a non-finite time derivative (xdot[7]")));
  }
}

TEST(SimbodyPlant, UnconnectedTorqueThrowsAndToolForceReadsZero) {
  const SimbodyPlant plant(Lwr());
  auto context = plant.CreateDefaultContext();
  Eigen::VectorXd xdot(14);
  EXPECT_THROW(plant.CalcTimeDerivatives(*context, xdot), std::exception);
  plant.get_torque_input_port().FixValue(context.get(), Eigen::VectorXd::Zero(7));
  EXPECT_NO_THROW(plant.CalcTimeDerivatives(*context, xdot));
}

// Each context (and each clone) gets its own SimTK::State: interleaved evaluations stay correct.
TEST(SimbodyPlant, ContextsDoNotShareWorkspaces) {
  const RobotModel model = Lwr();
  const SimbodyPlant plant(model);
  auto a = plant.CreateDefaultContext();
  plant.SetPositions(a.get(), Eigen::VectorXd::Constant(7, 0.4));
  auto b = a->Clone();
  plant.SetPositions(b.get(), Eigen::VectorXd::Constant(7, -0.4));
  RobotWorkspace ws = model.MakeWorkspace();
  for (int k = 0; k < 3; ++k) {
    for (Context* c : {a.get(), b.get()}) {
      const Eigen::VectorXd q = plant.GetPositions(*c);
      EXPECT_TRUE(plant.get_tool_position_output_port().Eval(*c).isApprox(
          model.StationPosition(ws, q, model.tool()), 1e-13));
      c->get_mutable_continuous_state()[0] += 0.01;
    }
  }
}

}  // namespace
}  // namespace dac::simbody
