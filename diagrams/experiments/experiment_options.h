#pragma once
/// ExperimentOptions — what a run of an experiment is asked for besides its scenario config:
/// where its files go, whether to plot, the browser viewer, and the overrides a command line
/// gives (the examples' CLI fills it: examples/common/cli.h). LoadExperimentConfig applies the
/// config file and the duration; the seed and prediction overrides are the caller's (each
/// scenario names its own seed keys).

#include <cstdint>
#include <filesystem>
#include <string>

namespace dac::experiments {

struct ExperimentOptions {
  double duration = 0.0;              ///< simulated time (s); 0: the config's
  std::filesystem::path out = "out";  ///< output folder (created)
  std::string config;                 ///< scenario config file (.json/.yaml/.yml); "": defaults
  std::uint64_t seed = 0;
  bool seed_given = false;
  bool predicted = false;    ///< LWR: the phantom's known motion (eq. 15)
  bool unpredicted = false;  ///< LWR: the sampled markers (eq. 17)
  bool no_plots = false;     ///< skip the matplotlib plots
  int viewer_port = -1;      ///< the live viewer's port: -1 none, 0 a free port
  std::string viewer_host = "127.0.0.1";
  double viewer_wait = 0.0;  ///< wait up to this long (s) for a first browser before the run
  double viewer_keep = 0.0;  ///< keep serving this long (s) after the run
};

}  // namespace dac::experiments
