#pragma once
/// What every example writes besides its log: the diagram as DOT and PNG (graphviz), and plots
/// made from the CSV by examples/plots/plot_log.py (python3-matplotlib).

#include <filesystem>
#include <future>
#include <string>
#include <vector>

#include "dac/systems/framework/system.h"

namespace dac::examples {

struct DiagramFiles {
  std::filesystem::path dot;
  std::filesystem::path png;
};

/// Writes DIR/<name>.dot and renders DIR/<name>_diagram.png with `dot`; throws naming the
/// command if graphviz fails.
DiagramFiles WriteDiagram(const systems::System& diagram, const std::filesystem::path& dir,
                          const std::string& name);

/// Writes DIR/<name>.dot now and renders the PNG in the background (a thread waiting for the
/// `dot` process): get() the future for the files, or graphviz's error.
std::future<DiagramFiles> WriteDiagramInBackground(const systems::System& diagram,
                                                   const std::filesystem::path& dir,
                                                   const std::string& name);

/// Runs the plotting script plot_log.py with these arguments; throws with its output if it fails.
void RunPlot(const std::vector<std::string>& arguments);

/// Runs another script of PlotScriptsDir() (e.g. "plot_experiment.py") the same way.
void RunPlotScript(const std::string& script, const std::vector<std::string>& arguments);

/// The Python interpreter the plots run with: $DAC_PYTHON if set, else the one CMake found with
/// matplotlib at configure time (a python3 on PATH may lack it, e.g. under pyenv).
std::string PythonInterpreter();

/// The folder holding the plotting scripts (installed or in the source tree).
std::filesystem::path PlotScriptsDir();

}  // namespace dac::examples
