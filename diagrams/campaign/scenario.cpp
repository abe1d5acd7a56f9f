#include "dac/diagrams/campaign/scenario.h"

#include <memory>
#include <stdexcept>

#include "dac/diagrams/experiments/experiment_configs.h"
#include "dac/diagrams/experiments/experiment_runs.h"

namespace dac::campaign {

namespace {

namespace ex = experiments;

template <class Config>
class ScenarioOf final : public Scenario {
 public:
  explicit ScenarioOf(std::string name) : name_(std::move(name)) {}
  const std::string& name() const override { return name_; }

  nlohmann::json DefaultConfig() const override { return ex::DumpConfig(Config::Default()); }

  nlohmann::json Effective(const ex::ConfigTree& tree) const override {
    return ex::DumpConfig(Read(tree));
  }

  void Build(const ex::ConfigTree& tree) const override {
    static_cast<void>(ex::MakeExperimentRun(Read(tree)));
  }

  ex::SimulationResult Simulate(const ex::ConfigTree& tree) const override {
    ex::SimulateOptions options;
    options.snapshots = false;
    return ex::SimulateExperiment(ex::MakeExperimentRun(Read(tree)), options);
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
