#pragma once
// Test support for dac_campaign run as a process: the mpirun command line that works on one
// machine (and as root in a container), spawning and killing a campaign, and reading its table
// and journal back.
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "examples/example_process.h"
#include "support/text_file.h"

namespace dac::experiments::testing {

// The MPI launcher CMake found ("" when the build has no MPI: the MPI tests skip).
inline std::string MpiExec() { return DAC_MPIEXEC; }

// `mpirun -n N` on this machine: allowed as root (containers), more ranks than cores allowed,
// no core binding (a rank's worker threads would share one core), TCP over loopback only (shared
// memory transports can fail in containers), the ob1 messaging layer (MPI_Init then skips probing
// the high-speed network layers, 0.2 s), and no leak check under AddressSanitizer (OpenMPI
// keeps its allocations to the end).
inline std::string MpiRun(int ranks) {
  return "env OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 "
         "ASAN_OPTIONS=\"${ASAN_OPTIONS}:detect_leaks=0\" timeout 120 " +
         MpiExec() + " -n " + std::to_string(ranks) +
         " --oversubscribe --bind-to none --mca pml ob1 --mca btl self,tcp"
         " --mca btl_tcp_if_include lo"
         " --mca oob_tcp_if_include lo ";
}

inline void WriteText(const std::filesystem::path& path, const std::string& text) {
  std::ofstream f(path);
  f << text;
  if (!f) throw std::runtime_error("cannot write " + path.string());
}

using test_support::ReadFile;

inline std::vector<std::string> SplitLines(const std::string& text) {
  std::vector<std::string> lines;
  std::stringstream s(text);
  for (std::string line; std::getline(s, line);) lines.push_back(line);
  return lines;
}

inline std::vector<std::string> SplitCells(const std::string& line) {
  std::vector<std::string> cells;
  std::string cell;
  std::stringstream s(line);
  while (std::getline(s, cell, ',')) cells.push_back(cell);
  if (!line.empty() && line.back() == ',') cells.emplace_back();
  return cells;
}

// The campaign's table without its timing column (wall_time_s): one string per row, header
// first. The specs of these tests ask for no timing metric.
inline std::vector<std::string> TableWithoutTiming(const std::filesystem::path& csv) {
  const std::vector<std::string> lines = SplitLines(ReadFile(csv));
  std::vector<std::string> rows;
  if (lines.empty()) return rows;
  const std::vector<std::string> header = SplitCells(lines[0]);
  std::size_t skip = header.size();
  for (std::size_t i = 0; i < header.size(); ++i) {
    if (header[i] == "wall_time_s") skip = i;
  }
  for (const std::string& line : lines) {
    const std::vector<std::string> cells = SplitCells(line);
    std::string row;
    for (std::size_t i = 0; i < cells.size(); ++i) {
      if (i == skip) continue;
      row += cells[i] + ",";
    }
    rows.push_back(row);
  }
  return rows;
}

// The journal's complete run lines (after its header line; a torn last line is not counted).
inline std::vector<std::string> JournalRuns(const std::filesystem::path& journal) {
  const std::string text = ReadFile(journal);
  std::vector<std::string> lines = SplitLines(text);
  if (!text.empty() && text.back() != '\n' && !lines.empty()) lines.pop_back();  // torn
  if (!lines.empty()) lines.erase(lines.begin());                                // header
  return lines;
}

// Starts `argv` (argv[0] a path) with stdout and stderr into `log`; returns its pid.
inline pid_t Spawn(const std::vector<std::string>& argv, const std::filesystem::path& log) {
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      dup2(fd, 1);
      dup2(fd, 2);
    }
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    execv(args[0], args.data());
    _exit(127);
  }
  return pid;
}

// Waits for `pid`; returns its exit code, or -signal if a signal ended it.
inline int Wait(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  if (WIFSIGNALED(status)) return -WTERMSIG(status);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1000;
}

// How many times `needle` occurs in `text`.
inline int Count(const std::string& text, const std::string& needle) {
  int n = 0;
  for (std::size_t at = text.find(needle); at != std::string::npos;
       at = text.find(needle, at + needle.size())) {
    ++n;
  }
  return n;
}

}  // namespace dac::experiments::testing
