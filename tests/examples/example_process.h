#pragma once
// Test support: runs an example binary of the build tree and captures its exit code and output.
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

namespace dac::experiments::testing {

struct ProcessResult {
  int exit_code = -1;
  std::string output;  // stdout and stderr
};

inline std::string ExamplePath(const std::string& name) {
  return std::string(DAC_BINARY_DIR) + "/bin/" + name;
}

inline ProcessResult RunProcess(const std::string& command) {
  ProcessResult r;
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (pipe == nullptr) return r;
  char buffer[4096];
  while (fgets(buffer, sizeof buffer, pipe) != nullptr) r.output += buffer;
  const int status = pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

// A fresh folder under the build tree for one test's outputs. ctest runs every test case in a
// process of its own, several at once: cases that share a suite's SetUpTestSuite run it each, so
// the folder also carries the process's test filter (one case's name under ctest), or two
// processes would empty each other's folder.
inline std::filesystem::path OutputDir(const std::string& test) {
  std::string filter = GTEST_FLAG_GET(filter);
  for (char& c : filter) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '.' && c != '_') c = '_';
  }
  const auto dir = std::filesystem::path(DAC_BINARY_DIR) / "test_outputs" / filter / test;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace dac::experiments::testing
