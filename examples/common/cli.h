#pragma once
/// The command line every experiment example shares (CLI11):
///
///   --duration S         simulated time (s, > 0; default: the config's)
///   --out DIR            output folder (created; default "out")
///   --config FILE        scenario config, JSON (.json) or YAML (.yaml/.yml): every parameter
///   --seed N             seed of the sensor noise / dropout (default: the config's); the LWR
///                        phantom also takes it as plant.seed (perturbation, noise, jitter)
///   --predicted          LWR only: the controller uses the phantom's known motion (eq. 15)
///   --unpredicted        LWR only: the sampled markers/cloud (eq. 17) (the default)
///   --no-plots           skip the matplotlib plots (the CSV, JSON, DOT and PNG diagram are
///                        still written)
///   --viewer [PORT]      serve the live browser viewer on http://127.0.0.1:PORT/ (alone: 7000;
///                        0: a free port); the URL is printed when the server is up
///   --viewer-host ADDR   the address the viewer binds (default 127.0.0.1: this host only;
///                        0.0.0.0 opens it to the network)
///   --viewer-wait S      with --viewer: wait up to S s for a first browser before the run
///   --viewer-keep S      with --viewer: keep serving S s after the run (default 0)
///   (every run also writes DIR/<name>.html, its replay in one self-contained page)
///
/// Command-line values override the config file's.

#include <functional>

#include <CLI/CLI.hpp>

#include "dac/diagrams/experiments/experiment_options.h"

namespace dac::examples {

using experiments::ExperimentOptions;

/// Adds the options above to `app` (the prediction flags only if `with_prediction`).
void AddCommonOptions(CLI::App& app, ExperimentOptions* options, bool with_prediction);
/// After parsing: records which of them were given (seed_given) and the --viewer port.
void FinishCommonOptions(const CLI::App& app, ExperimentOptions* options);

/// Wraps a program's body: any exception is printed as "<program>: error: <what>" on stderr,
/// with exit code 1 (config errors name the file and key); 0 otherwise.
int RunMain(const char* program, const std::function<void()>& body);

}  // namespace dac::examples
