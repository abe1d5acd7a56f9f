// The flagship run (dac_lwr_phantom: the LWR 4+ over the moving phantom, 30 s, the operator
// pushing and pulling away) with the SimbodyPlant as the robot, against the same run with the
// default MultibodyPlant: the same controller against Simbody's forward dynamics of the same URDF.
// Both runs go through RunExperiment as the example does (no plots), and their summaries must
// agree: every engage and disengage time within 2 ms, min clearance within 0.1 mm.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "dac/diagrams/experiments/experiment_configs.h"
#include "dac/diagrams/experiments/experiment_runner.h"
#include "dac/diagrams/experiments/experiment_runs.h"
#include "dac/diagrams/lwr_phantom.h"
#include "dac/diagrams/robot_choice.h"

namespace dac::experiments {
namespace {

namespace fs = std::filesystem;

nlohmann::json RunFlagship(const diagrams::RobotChoice& robot, const std::string& tag) {
  const LwrPhantomExampleConfig config = LwrPhantomExampleConfig::Default();
  // The example's run, on `robot` instead of the config's plant choice.
  ExperimentRun run = MakeExperimentRun(config);
  run.title += " (" + tag + ")";
  run.experiment = diagrams::BuildLwrPhantom(config.scenario, robot);
  ExperimentOptions options;
  options.out = fs::path(DAC_BINARY_DIR) / "tests" / "simbody_plant_flagship" / tag;
  options.no_plots = true;
  const ExperimentResult result = RunExperiment(std::move(run), options);
  std::printf("%s: %s\n", tag.c_str(), result.summary.dump().c_str());
  return result.summary;
}

TEST(SimbodyPlantFlagship, SwitchTimesAndClearanceMatchTheDefaultPlant) {
  ASSERT_EQ(LwrPhantomExampleConfig::Default().run.duration, 30.0);
  const nlohmann::json own = RunFlagship(diagrams::RobotChoice::SimulatedPlant(), "multibody");
  const nlohmann::json simbody = RunFlagship(diagrams::RobotChoice::SimbodyPlant(), "simbody");

  for (const char* key : {"engage_times_s", "disengage_times_s"}) {
    SCOPED_TRACE(key);
    ASSERT_GE(own[key].size(), 1u);
    ASSERT_EQ(simbody[key].size(), own[key].size())
        << "multibody " << own[key].dump() << ", simbody " << simbody[key].dump();
    for (std::size_t i = 0; i < own[key].size(); ++i) {
      EXPECT_NEAR(simbody[key][i].get<double>(), own[key][i].get<double>(), 2e-3) << "switch " << i;
    }
  }
  const double clearance = own["min_clearance_m"].get<double>();
  EXPECT_GT(clearance, 0.0);
  EXPECT_NEAR(simbody["min_clearance_m"].get<double>(), clearance, 1e-4);
  // The level set while engaged is reported too (no bound asked; printed above).
  EXPECT_TRUE(std::isfinite(simbody["level_set_rms_engaged"].get<double>()));
}

}  // namespace
}  // namespace dac::experiments
