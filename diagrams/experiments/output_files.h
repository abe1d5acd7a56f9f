#pragma once
/// What every example writes besides its log: the diagram as DOT and PNG (graphviz), and plots
/// made from the CSV by the scripts of diagrams/experiments/plots (python3-matplotlib), which
/// are embedded in the library: an installed program needs no source tree to plot.

#include <filesystem>
#include <future>
#include <span>
#include <string>
#include <vector>

#include "dac/systems/framework/embedded_file.h"
#include "dac/systems/framework/system.h"

namespace dac::experiments {

using systems::EmbeddedFile;

struct DiagramFiles {
  std::filesystem::path dot;
  std::filesystem::path png;
};

/// Writes DIR/<name>.dot and renders DIR/<name>_diagram.png with `dot`; throws naming the
/// command if graphviz fails. When DIR already holds this very .dot text and a picture no older
/// than it (the same diagram run again into the same folder), neither is written again and `dot`
/// does not run.
DiagramFiles WriteDiagram(const systems::System& diagram, const std::filesystem::path& dir,
                          const std::string& name);

/// Writes DIR/<name>.dot now and renders the PNG in the background (a thread waiting for the
/// `dot` process): get() the future for the files, or graphviz's error.
std::future<DiagramFiles> WriteDiagramInBackground(const systems::System& diagram,
                                                   const std::filesystem::path& dir,
                                                   const std::string& name);

/// Runs the plotting script plot_log.py with these arguments; throws with its output if it fails.
void RunPlot(const std::vector<std::string>& arguments);

/// Runs another plotting script (e.g. "plot_experiment.py") the same way: the embedded one, or
/// the file of that name in $DAC_PLOT_SCRIPTS when set (to try an edited script without a
/// rebuild). Throws std::invalid_argument for an unknown script, naming the known ones.
void RunPlotScript(const std::string& script, const std::vector<std::string>& arguments);

/// The Python interpreter the plots run with: $DAC_PYTHON if set, else the one CMake found with
/// matplotlib at configure time (a python3 on PATH may lack it, e.g. under pyenv).
std::string PythonInterpreter();

/// The text of an embedded plotting script ("plot_log.py", "plot_experiment.py",
/// "plot_campaign.py"); throws std::invalid_argument naming the known ones.
std::string_view PlotScript(const std::string& script);

/// The embedded plotting scripts (generated at build time).
std::span<const EmbeddedFile> EmbeddedPlotScripts();

}  // namespace dac::experiments
