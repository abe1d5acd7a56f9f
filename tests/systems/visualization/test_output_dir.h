#pragma once
// Test support: a fresh output folder per test under the build tree.
#include <filesystem>
#include <string>

namespace dac::visualization::testing {

/// A fresh, empty folder under the build tree.
inline std::filesystem::path FreshDir(const std::string& name) {
  const auto dir = std::filesystem::path(DAC_BINARY_DIR) / "test_outputs" / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace dac::visualization::testing
