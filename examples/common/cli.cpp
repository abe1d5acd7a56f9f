#include "examples/common/cli.h"

#include <exception>
#include <iostream>

namespace dac::examples {

void AddCommonOptions(CLI::App& app, ExperimentOptions* options, bool with_prediction) {
  app.add_option("--duration", options->duration, "simulated time in seconds (> 0)")
      ->check(CLI::PositiveNumber);
  app.add_option("--out", options->out, "output folder (created if missing)");
  app.add_option("--config", options->config, "scenario config file (.json, .yaml or .yml)")
      ->check(CLI::ExistingFile);
  app.add_option("--seed", options->seed,
                 "seed of the sensor's noise and dropout (LWR phantom: also plant.seed)");
  if (with_prediction) {
    auto* p = app.add_flag("--predicted", options->predicted,
                           "the controller uses the phantom's known motion (eq. 15)");
    auto* u = app.add_flag("--unpredicted", options->unpredicted,
                           "the controller sees only the sampled markers/cloud (eq. 17, default)");
    p->excludes(u);
    u->excludes(p);
  }
  app.add_flag("--no-plots", options->no_plots, "do not run the matplotlib plots");
  // --viewer takes an optional port: the text is read in FinishCommonOptions.
  app.add_option("--viewer", "serve the live browser viewer on this port (alone: 7000; 0: any)")
      ->expected(0, 1)
      ->check(CLI::Range(0, 65535));
  app.add_option("--viewer-host", options->viewer_host,
                 "address the viewer binds (default 127.0.0.1; 0.0.0.0: every interface)");
  app.add_option("--viewer-wait", options->viewer_wait,
                 "with --viewer: wait up to S s for a first browser before the run")
      ->check(CLI::Range(0.0, 3600.0));
  app.add_option("--viewer-keep", options->viewer_keep,
                 "with --viewer: keep serving S s after the run")
      ->check(CLI::Range(0.0, 86400.0));
}

void FinishCommonOptions(const CLI::App& app, ExperimentOptions* options) {
  options->seed_given = app.count("--seed") > 0;
  if (app.count("--viewer") > 0) {
    const auto values = app.get_option("--viewer")->results();
    options->viewer_port = values.empty() || values[0].empty() ? 7000 : std::stoi(values[0]);
  }
}

int RunMain(const char* program, const std::function<void()>& body) {
  try {
    body();
    return 0;
  } catch (const std::exception& e) {
    std::cerr << program << ": error: " << e.what() << std::endl;
    return 1;
  }
}

}  // namespace dac::examples
