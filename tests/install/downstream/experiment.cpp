// A user's experiments from the installed package alone: the paper's three scenarios from their
// defaults (their models and surface template are embedded in the library: package://dac/...),
// each simulated for 0.2 s, then the planar known-motion run written with its files and plots
// into argv[1]. run_downstream.cmake runs it under strace and fails if it opens anything of the
// source or build tree.
#include <cstdio>
#include <filesystem>
#include <string>

#include <dac/diagrams/experiments/experiment_runner.h>
#include <dac/diagrams/experiments/experiment_runs.h>

namespace xp = dac::experiments;

template <class Config>
bool Simulates(const char* name) {
  Config config = Config::Default();
  config.run.duration = 0.2;
  const xp::SimulationResult result =
      xp::SimulateExperiment(xp::MakeExperimentRun(config), {.snapshots = false});
  const double t = result.summary.at("sim_time_s").get<double>();
  std::printf("%s: %zu log rows to t = %.3f s\n", name,
              static_cast<std::size_t>(result.log.num_rows()), t);
  return t >= 0.2 - 1e-9 && result.log.num_rows() > 0;
}

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: downstream_experiment OUT_DIR\n");
    return 2;
  }
  try {
    bool ok = Simulates<xp::PlanarKnownExampleConfig>("planar_known") &&
              Simulates<xp::PlanarUnknownExampleConfig>("planar_unknown") &&
              Simulates<xp::LwrPhantomExampleConfig>("lwr_phantom");
    auto config = xp::PlanarKnownExampleConfig::Default();
    config.run.duration = 0.2;
    xp::ExperimentOptions options;
    options.out = argv[1];
    const xp::ExperimentResult result = xp::RunExperiment(xp::MakeExperimentRun(config), options);
    for (const auto& file : result.files) {
      const bool exists = std::filesystem::exists(file);
      ok = ok && exists;
      std::printf("%s %s\n", exists ? "wrote" : "MISSING", file.string().c_str());
    }
    return ok ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "downstream_experiment: %s\n", e.what());
    return 1;
  }
}
