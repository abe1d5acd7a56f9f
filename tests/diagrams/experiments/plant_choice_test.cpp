// The plant section of the LWR phantom scenario (diagrams/plant_effects.h) and PlantRobotChoice:
//  - the default config builds exactly the scenario's blocks (none added), each effect adds its
//    named blocks only, and a perturbed plant gives the controller the nominal model;
//  - the first engage of the paper's run (8 s: down to the surface, engage near 4.3 s, push
//    with up to 20 N) under (a) Simbody's dynamics, (b) a 10 % mass / inertia perturbation with
//    1 cm CoM offsets, (c) friction + torque noise + command jitter: each engages and the tool
//    stays on the near side of the true surface with a clearance of several millimetres (the
//    paper's claim: the constraint holds under moderate model error);
//  - the config reader names the plant keys at fault;
//  - run.integrator rk3 integrates friction and torque noise as Adams does, with fewer derivative
//    evaluations, and the key takes only its listed names.
#include "dac/diagrams/plant_effects.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <regex>
#include <set>
#include <string>

#include "dac/diagrams/experiments/config_io.h"
#include "dac/diagrams/experiments/experiment_configs.h"
#include "dac/diagrams/experiments/experiment_runner.h"
#include "dac/diagrams/experiments/experiment_runs.h"
#include "dac/diagrams/lwr_phantom.h"
#include "dac/systems/analysis/simulator.h"
#include "dac/systems/analysis/simulator_config.h"
#include "dac/systems/constraints/implicit_field.h"
#include "dac/systems/multibody/multibody_plant.h"
#include "dac/systems/multibody/simbody/simbody_plant.h"

namespace dac::experiments {
namespace {

using ::testing::HasSubstr;

std::set<std::string> SubsystemNames(const systems::Diagram& diagram) {
  std::set<std::string> names;
  for (int i = 0; i < diagram.num_subsystems(); ++i) {
    names.insert(diagram.get_subsystem(i).get_name());
  }
  return names;
}

const std::set<std::string> kScenarioBlocks = {
    "robot",  "actuator",   "phantom",     "true_surface", "true_field",  "field", "surface",
    "sensor", "controller", "torque_hold", "hand_path",    "hand_target", "hand"};

diagrams::ExperimentDiagram Build(const diagrams::LwrPhantomConfig& c) {
  return diagrams::BuildLwrPhantom(c, diagrams::PlantRobotChoice(c.plant));
}

TEST(PlantConfig, DefaultBuildsTheScenarioUnchanged) {
  const auto c = diagrams::LwrPhantomConfig::Default();
  const auto with_choice = Build(c);
  const auto plain = diagrams::BuildLwrPhantom(c);
  EXPECT_EQ(SubsystemNames(*with_choice.diagram), kScenarioBlocks);
  EXPECT_EQ(with_choice.diagram->num_subsystems(), plain.diagram->num_subsystems());
  EXPECT_NE(dynamic_cast<const multibody::MultibodyPlant*>(
                &with_choice.diagram->GetSubsystemByName("robot")),
            nullptr);
}

TEST(PlantConfig, EachEffectAddsItsBlocksOnly) {
  auto c = diagrams::LwrPhantomConfig::Default();
  c.plant.coulomb_friction = Eigen::VectorXd::Constant(1, 0.5);
  auto names = SubsystemNames(*Build(c).diagram);
  auto expected = kScenarioBlocks;
  expected.insert({"friction", "plant_torque"});
  EXPECT_EQ(names, expected);

  c = diagrams::LwrPhantomConfig::Default();
  c.plant.torque_noise_sigma = Eigen::VectorXd::Constant(1, 0.1);
  c.plant.period_jitter = 2e-4;
  expected = kScenarioBlocks;
  expected.insert({"torque_noise", "plant_torque"});
  EXPECT_EQ(SubsystemNames(*Build(c).diagram), expected);

  c = diagrams::LwrPhantomConfig::Default();
  c.plant.mass_percent = 10.0;
  const auto perturbed = Build(c);
  expected = kScenarioBlocks;
  expected.insert("controller_model");
  EXPECT_EQ(SubsystemNames(*perturbed.diagram), expected);
  // The plant runs the perturbed model, the experiment (and the controller) keep the nominal.
  const auto& plant = dynamic_cast<const multibody::MultibodyPlant&>(
      perturbed.diagram->GetSubsystemByName("robot"));
  EXPECT_NE(plant.model().total_mass(), perturbed.model.total_mass());
  EXPECT_EQ(perturbed.model.total_mass(),
            diagrams::BuildLwrPhantom(diagrams::LwrPhantomConfig::Default()).model.total_mass());

  c.plant.dynamics = diagrams::PlantDynamics::kSimbody;
  const auto simbody = Build(c);
  const auto& splant =
      dynamic_cast<const simbody::SimbodyPlant&>(simbody.diagram->GetSubsystemByName("robot"));
  EXPECT_NE(splant.model().total_mass(), simbody.model.total_mass());
}

TEST(PlantConfig, RejectsWhatOnlyTheWiringKnowsNamingTheKey) {
  auto c = diagrams::LwrPhantomConfig::Default();
  c.plant.coulomb_friction = Eigen::VectorXd::Ones(3);
  EXPECT_THAT([&] { Build(c); }, ::testing::ThrowsMessage<std::invalid_argument>(
                                     HasSubstr("'plant.coulomb_friction' has 3 entries")));
  c = diagrams::LwrPhantomConfig::Default();
  c.plant.period_jitter = 1e-3;
  EXPECT_THAT([&] { Build(c); },
              ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("'plant.period_jitter'")));
  c = diagrams::LwrPhantomConfig::Default();
  c.plant.dynamics =
      diagrams::PlantDynamics::kSimbody;  // but the default RobotChoice: a MultibodyPlant
  EXPECT_THAT([&] { diagrams::BuildLwrPhantom(c); },
              ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("PlantRobotChoice")));
  // A choice of the right kind passes the check; the wrong kind fails it, whatever its name.
  EXPECT_NO_THROW(diagrams::CheckPlantRobot(c.plant, diagrams::PlantRobotChoice(c.plant), "s"));
  diagrams::RobotChoice renamed = diagrams::RobotChoice::SimulatedPlant();
  renamed.description = "Simbody plant (SimbodyPlant)";
  EXPECT_THAT([&] { diagrams::CheckPlantRobot(c.plant, renamed, "s"); },
              ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("'plant.dynamics'")));
}

TEST(PlantConfig, TheConfigFileNamesThePlantKeys) {
  auto read = [](const std::string& text, const std::string& format = "yaml") {
    LwrPhantomExampleConfig c = LwrPhantomExampleConfig::Default();
    ConfigReader::Read(ParseConfigText(text, format, "p." + format), c,
                       [](auto& v, auto& x) { VisitFields(v, x); });
    return c;
  };
  const auto c = read(
      "plant:\n  dynamics: simbody\n  mass_percent: 10\n  coulomb_friction: 0.5\n"
      "  viscous_friction: [1, 1, 1, 1, 1, 1, 1]\n  period_jitter: 0.0002\n  seed: 9\n");
  EXPECT_EQ(c.scenario.plant.dynamics, diagrams::PlantDynamics::kSimbody);
  EXPECT_EQ(c.scenario.plant.mass_percent, 10.0);
  EXPECT_EQ(c.scenario.plant.coulomb_friction, Eigen::VectorXd::Constant(1, 0.5));
  EXPECT_EQ(c.scenario.plant.viscous_friction.size(), 7);
  EXPECT_EQ(c.scenario.plant.seed, 9u);
  auto fails = [&](const std::string& yaml, const std::string& what) {
    EXPECT_THAT([&] { read(yaml); }, ::testing::ThrowsMessage<ConfigError>(HasSubstr(what)))
        << yaml;
  };
  fails("plant:\n  dynamics: ode\n", "'plant.dynamics'");
  fails("plant:\n  dynamics: ode\n", "'nominal', 'simbody'");  // the names listed
  fails("plant:\n  mass_percent: 100\n", "'plant.mass_percent'");
  fails("plant:\n  torque_noise_sigma: -1\n", "'plant.torque_noise_sigma'");
  // Its rule against the controller period (outside the plant's section) is checked once, when
  // the scenario is built: the file's value is refused there, naming the key.
  const auto jittery = read("plant:\n  period_jitter: 0.001\n");
  EXPECT_THAT([&] { diagrams::BuildLwrPhantom(jittery.scenario); },
              ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("'plant.period_jitter'")));
  fails("plant:\n  friction_velocity: 0\n", "'plant.friction_velocity'");
  fails("plant:\n  stiction: 1\n", "stiction");
  // The writer's dump reads back to the same plant.
  LwrPhantomExampleConfig d = LwrPhantomExampleConfig::Default();
  d.scenario.plant = c.scenario.plant;
  const auto json = ConfigWriter::Write(d, [](auto& v, auto& x) { VisitFields(v, x); });
  const auto back = read(json.dump(), "json");
  EXPECT_EQ(back.scenario.plant.coulomb_friction, c.scenario.plant.coulomb_friction);
  EXPECT_EQ(back.scenario.plant.dynamics, diagrams::PlantDynamics::kSimbody);
  EXPECT_EQ(json.at("plant").at("dynamics"), "simbody");
}

// The first engage of the paper's run under `c`: first engage time, the smallest signed
// clearance (tool above the nearest true-surface point along the phantom's normal) and whether
// the tool is engaged at the end.
struct FirstEngage {
  double engage_time = std::numeric_limits<double>::quiet_NaN();
  double min_signed_clearance = std::numeric_limits<double>::infinity();
  bool engaged_at_end = false;
};

FirstEngage RunFirstEngage(const diagrams::LwrPhantomConfig& c, double duration) {
  const auto experiment = Build(c);
  const systems::Diagram& diagram = *experiment.diagram;
  systems::SimulatorConfig config = systems::NonStiffConfig();
  config.relative_tolerance = 1e-3;
  config.progress_bar = false;
  systems::Simulator simulator(diagram, nullptr, config);
  FirstEngage r;
  const Eigen::Vector3d n = c.phantom.normal.normalized();
  for (double t = 0.0; t <= duration + 1e-9; t += 0.01) {
    simulator.AdvanceTo(t);
    const auto& context = simulator.get_context();
    const Eigen::Vector3d x = diagram.GetOutputPort("tool_position").Eval(context);
    const bool engaged = diagram.GetOutputPort("engaged").Eval(context)[0] > 0.5;
    if (engaged && std::isnan(r.engage_time)) r.engage_time = t;
    r.engaged_at_end = engaged;
    const auto& truth = diagram.GetOutputPort("true_field")
                            .EvalAbstract(context)
                            .get_value<constraints::ImplicitField>();
    const auto nearest = truth.NearestDistance(x);
    const Eigen::Vector3d p = truth.cloud().positions().col(nearest.index);
    r.min_signed_clearance = std::min(r.min_signed_clearance, (x - p).dot(n));
  }
  return r;
}

void ExpectEngagesAndStaysOut(const FirstEngage& r, const std::string& what) {
  EXPECT_GT(r.engage_time, 3.0) << what;  // the nominal run engages at 4.28 s
  EXPECT_LT(r.engage_time, 6.0) << what;
  EXPECT_TRUE(r.engaged_at_end) << what;  // held on the surface under the 20 N push
  // The nominal run keeps 10.2 mm; the constraint surface is ≈ 13 mm above the true surface.
  EXPECT_GT(r.min_signed_clearance, 0.005) << what;
}

constexpr double kDuration = 8.0;

TEST(PlantEffectsRun, SimbodyDynamics) {
  auto c = diagrams::LwrPhantomConfig::Default();
  c.plant.dynamics = diagrams::PlantDynamics::kSimbody;
  ExpectEngagesAndStaysOut(RunFirstEngage(c, kDuration), "simbody");
}

TEST(PlantEffectsRun, TenPercentMassAndInertiaPerturbation) {
  auto c = diagrams::LwrPhantomConfig::Default();
  c.plant.mass_percent = 10.0;
  c.plant.inertia_percent = 10.0;
  c.plant.com_offset_m = 0.01;
  for (std::uint64_t seed : {1u, 2u}) {
    c.plant.seed = seed;
    ExpectEngagesAndStaysOut(RunFirstEngage(c, kDuration), "seed " + std::to_string(seed));
  }
}

TEST(PlantEffectsRun, FrictionNoiseAndJitter) {
  auto c = diagrams::LwrPhantomConfig::Default();
  c.plant.coulomb_friction = Eigen::VectorXd::Constant(1, 0.5);
  c.plant.viscous_friction = Eigen::VectorXd::Constant(1, 0.2);
  c.plant.torque_noise_sigma = Eigen::VectorXd::Constant(1, 0.2);
  c.plant.period_jitter = 3e-4;
  c.plant.seed = 4;
  ExpectEngagesAndStaysOut(RunFirstEngage(c, kDuration), "friction + noise + jitter");
}

// The derivative evaluations of a run, from its summary's "simulator" line.
long RhsEvaluations(const nlohmann::json& summary) {
  const std::string line = summary.at("simulator").get<std::string>();
  std::smatch m;
  if (!std::regex_search(line, m, std::regex("rhs evaluations ([0-9]+)"))) {
    ADD_FAILURE() << line;
    return 0;
  }
  return std::stol(m[1]);
}

// Friction and torque noise put millisecond transients into the joints' velocities: Adams,
// restarted at order 1 by every 1 kHz tick, needs several small steps through them, rk3 one. The
// two agree on what the run reports.
TEST(PlantEffectsRun, Rk3IntegratesFrictionAndNoiseLikeAdamsWithFewerEvaluations) {
  LwrPhantomExampleConfig c = LwrPhantomExampleConfig::Default();
  c.run.duration = 5.0;
  c.scenario.plant.coulomb_friction = Eigen::VectorXd::Constant(1, 0.15);
  c.scenario.plant.torque_noise_sigma = Eigen::VectorXd::Constant(1, 0.1);
  c.scenario.plant.seed = 3;
  nlohmann::json summary[2];
  for (int k = 0; k < 2; ++k) {
    c.run.integrator = k == 0 ? RunIntegrator::kAdams : RunIntegrator::kRk3;
    SimulateOptions options;
    options.snapshots = false;
    summary[k] = SimulateExperiment(MakeExperimentRun(c), options).summary;
  }
  EXPECT_LT(RhsEvaluations(summary[1]), RhsEvaluations(summary[0]) / 2);
  EXPECT_NEAR(summary[1].at("min_signed_clearance_m").get<double>(),
              summary[0].at("min_signed_clearance_m").get<double>(), 1e-4);
  EXPECT_NEAR(summary[1].at("first_engage_s").get<double>(),
              summary[0].at("first_engage_s").get<double>(), 0.01);

  auto read = [](const std::string& text) {
    LwrPhantomExampleConfig r = LwrPhantomExampleConfig::Default();
    ConfigReader::Read(ParseConfigText(text, "yaml", "i.yaml"), r,
                       [](auto& v, auto& x) { VisitFields(v, x); });
    return r;
  };
  EXPECT_EQ(read("run:\n  integrator: rk5\n").run.integrator, RunIntegrator::kRk5);
  EXPECT_EQ(SimulatorConfigFor(RunIntegrator::kRk5, 1e-3).explicit_rk_order, 5);
  EXPECT_EQ(SimulatorConfigFor(RunIntegrator::kRk4, 1e-3).integrator,
            systems::IntegratorScheme::kArkodeExplicitRk);
  EXPECT_EQ(SimulatorConfigFor(RunIntegrator::kAdams, 1e-4).relative_tolerance, 1e-4);
  EXPECT_THAT([&] { read("run:\n  integrator: euler\n"); },
              ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("'run.integrator'")));
}

}  // namespace
}  // namespace dac::experiments
