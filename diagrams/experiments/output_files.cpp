#include "dac/diagrams/experiments/output_files.h"

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string_view>

namespace dac::experiments {

namespace {
std::string Quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'') {
      out += "'\\''";
    } else {
      out += c;
    }
  }
  return out + "'";
}

void Run(const std::string& command, const char* what) {
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (pipe == nullptr) throw std::runtime_error(std::string(what) + ": cannot run " + command);
  std::string output;
  char buffer[512];
  while (fgets(buffer, sizeof buffer, pipe) != nullptr) output += buffer;
  if (pclose(pipe) != 0) {
    throw std::runtime_error(std::string(what) + " failed: " + command + "\n" + output);
  }
}
}  // namespace

std::string_view PlotScript(const std::string& script) {
  if (const EmbeddedFile* f = systems::FindEmbeddedFile(EmbeddedPlotScripts(), script)) {
    return f->bytes;
  }
  throw std::invalid_argument("no plot script '" + script + "' (" +
                              systems::EmbeddedFileNames(EmbeddedPlotScripts()) + ")");
}

namespace {
// The .dot file and whether its picture must be drawn: not when the folder already holds this
// very text and a picture no older than it (a run again into the same folder), so `dot` (0.2 s,
// the most of a short run) runs only for a diagram that changed. A picture deleted or older than
// its text is drawn again.
struct DotFile {
  DiagramFiles files;
  bool draw = true;
};
DotFile WriteDot(const systems::System& diagram, const std::filesystem::path& dir,
                 const std::string& name) {
  namespace fs = std::filesystem;
  DotFile out{{dir / (name + ".dot"), dir / (name + "_diagram.png")}};
  const std::string text = diagram.GetGraphvizString();
  std::error_code ec;
  if (fs::is_regular_file(out.files.dot, ec) && fs::is_regular_file(out.files.png, ec) &&
      fs::last_write_time(out.files.png, ec) >= fs::last_write_time(out.files.dot, ec) && !ec) {
    std::ifstream in(out.files.dot, std::ios::binary);
    const std::string old((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (in.good() || in.eof()) out.draw = old != text;
    if (!out.draw) return out;
  }
  std::ofstream file(out.files.dot);
  file << text;
  if (!file) throw std::runtime_error("cannot write '" + out.files.dot.string() + "'");
  return out;
}
void RenderPng(const DotFile& dot) {
  if (!dot.draw) return;
  const DiagramFiles& files = dot.files;
  Run("dot -Tpng -o " + Quote(files.png.string()) + " " + Quote(files.dot.string()),
      "graphviz (dot)");
}
}  // namespace

DiagramFiles WriteDiagram(const systems::System& diagram, const std::filesystem::path& dir,
                          const std::string& name) {
  const DotFile dot = WriteDot(diagram, dir, name);
  RenderPng(dot);
  return dot.files;
}

std::future<DiagramFiles> WriteDiagramInBackground(const systems::System& diagram,
                                                   const std::filesystem::path& dir,
                                                   const std::string& name) {
  const DotFile dot = WriteDot(diagram, dir, name);
  if (!dot.draw) {
    std::promise<DiagramFiles> drawn;
    drawn.set_value(dot.files);
    return drawn.get_future();
  }
  return std::async(std::launch::async, [dot] {
    RenderPng(dot);
    return dot.files;
  });
}

std::string PythonInterpreter() {
  if (const char* env = std::getenv("DAC_PYTHON")) return env;
#ifdef DAC_PYTHON_EXECUTABLE
  return DAC_PYTHON_EXECUTABLE;
#else
  return "python3";
#endif
}

void RunPlotScript(const std::string& script, const std::vector<std::string>& arguments) {
  // $DAC_PLOT_SCRIPTS: a folder of edited scripts (development); otherwise the embedded text,
  // run with -c (its argv[0] set to the script's name for argparse's messages).
  std::string command = Quote(PythonInterpreter()) + " ";
  if (const char* dir = std::getenv("DAC_PLOT_SCRIPTS")) {
    command += Quote((std::filesystem::path(dir) / script).string());
  } else {
    command += "-c " + Quote("import sys; sys.argv[0] = '" + script + "'\n" +
                             std::string(PlotScript(script)));
  }
  for (const auto& a : arguments) command += " " + Quote(a);
  Run(command, "plotting (python3-matplotlib)");
}

void RunPlot(const std::vector<std::string>& arguments) { RunPlotScript("plot_log.py", arguments); }

}  // namespace dac::experiments
