#include "examples/campaign/scenario.h"

#include <memory>
#include <stdexcept>

#include "dac/diagrams/lwr_phantom.h"
#include "dac/diagrams/planar_known_motion.h"
#include "dac/diagrams/planar_unknown_motion.h"
#include "examples/common/experiment_configs.h"
#include "examples/common/plant_choice.h"

namespace dac::campaign {

namespace {

namespace ex = examples;

// The ExperimentRun of each example program, as its main makes it (without the files' fields).
ex::ExperimentRun MakeRun(const ex::LwrPhantomExampleConfig& c) {
  diagrams::ExperimentDiagram experiment =
      diagrams::BuildLwrPhantom(c.scenario, ex::PlantRobotChoice(c.scenario.plant));
  return ex::ExperimentRun{.name = "lwr_phantom",
                           .title = "LWR 4+ on the moving phantom",
                           .kind = "lwr",
                           .experiment = std::move(experiment),
                           .run = c.run,
                           .has_tracking = false,
                           .has_settling = false,
                           .f_engage = c.scenario.controller.engage_level,
                           .f_disengage = c.scenario.controller.disengage_level,
                           .config = nlohmann::json::object()};
}

ex::ExperimentRun MakeRun(const ex::PlanarKnownExampleConfig& c) {
  return ex::ExperimentRun{.name = "planar_known",
                           .title = "Planar arm, known surface motion",
                           .kind = "planar",
                           .experiment = diagrams::BuildPlanarKnownMotion(c.scenario),
                           .run = c.run,
                           .has_tracking = true,
                           .has_settling = true,
                           .config = nlohmann::json::object()};
}

ex::ExperimentRun MakeRun(const ex::PlanarUnknownExampleConfig& c) {
  return ex::ExperimentRun{.name = "planar_unknown",
                           .title = "Planar arm, unknown surface motion",
                           .kind = "planar",
                           .experiment = diagrams::BuildPlanarUnknownMotion(c.scenario),
                           .run = c.run,
                           .has_tracking = true,
                           .has_settling = true,
                           .config = nlohmann::json::object()};
}

template <class Config>
class ScenarioOf final : public Scenario {
 public:
  explicit ScenarioOf(std::string name) : name_(std::move(name)) {}
  const std::string& name() const override { return name_; }

  nlohmann::json DefaultConfig() const override { return ex::DumpConfig(Config::Default()); }

  nlohmann::json Effective(const ex::ConfigTree& tree) const override {
    return ex::DumpConfig(Read(tree));
  }

  ex::SimulationResult Simulate(const ex::ConfigTree& tree) const override {
    ex::SimulateOptions options;
    options.snapshots = false;
    return ex::SimulateExperiment(MakeRun(Read(tree)), options);
  }

 private:
  static Config Read(const ex::ConfigTree& tree) {
    Config c = Config::Default();
    ex::ConfigReader::Read(tree, c, [](ex::ConfigReader& r, Config& x) { VisitFields(r, x); });
    return c;
  }
  std::string name_;
};

struct Registry {
  std::vector<std::unique_ptr<Scenario>> scenarios;
  Registry() {
    scenarios.push_back(std::make_unique<ScenarioOf<ex::LwrPhantomExampleConfig>>("lwr_phantom"));
    scenarios.push_back(std::make_unique<ScenarioOf<ex::PlanarKnownExampleConfig>>("planar_known"));
    scenarios.push_back(
        std::make_unique<ScenarioOf<ex::PlanarUnknownExampleConfig>>("planar_unknown"));
  }
};

const Registry& TheRegistry() {
  static const Registry registry;  // built once, read-only afterwards
  return registry;
}

}  // namespace

std::vector<std::string> ScenarioNames() {
  std::vector<std::string> names;
  for (const auto& s : TheRegistry().scenarios) names.push_back(s->name());
  return names;
}

const Scenario& FindScenario(const std::string& name) {
  std::string list;
  for (const auto& s : TheRegistry().scenarios) {
    if (s->name() == name) return *s;
    list += (list.empty() ? "'" : ", '") + s->name() + "'";
  }
  throw std::invalid_argument("unknown scenario '" + name + "' (known: " + list + ")");
}

}  // namespace dac::campaign
