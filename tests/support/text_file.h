#pragma once
// Reading what a test's program or block wrote: a whole file as text, and how often a string
// occurs in it.
#include <cstddef>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace dac::test_support {

/// The whole file, byte for byte ("" if it cannot be opened).
inline std::string ReadFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// How many times `what` (non-empty) starts in `text`, overlaps included.
inline std::size_t CountOccurrences(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) {
    ++n;
  }
  return n;
}

}  // namespace dac::test_support
