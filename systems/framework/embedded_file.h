#pragma once
/// EmbeddedFile — a file built into a library (cmake/embed_files.cmake writes the table of a
/// library's files as a function returning std::span<const EmbeddedFile>): the viewer's page and
/// three.js, the scenarios' models and templates, the plotting scripts. A program that uses them
/// reads nothing at run time from the source tree or from a path fixed when it was configured.

#include <span>
#include <string>
#include <string_view>

namespace dac::systems {

struct EmbeddedFile {
  std::string_view path;   ///< its name in the table, e.g. "models/lwr4plus.urdf"
  std::string_view bytes;  ///< the file's contents at build time
};

/// The file of `files` named `path`, or nullptr.
inline const EmbeddedFile* FindEmbeddedFile(std::span<const EmbeddedFile> files,
                                            std::string_view path) {
  for (const EmbeddedFile& f : files) {
    if (f.path == path) return &f;
  }
  return nullptr;
}

/// The names of `files`, each after `prefix`, joined by ", " (for the message that refuses a
/// name none of them has).
inline std::string EmbeddedFileNames(std::span<const EmbeddedFile> files,
                                     std::string_view prefix = {}) {
  std::string names;
  for (const EmbeddedFile& f : files) {
    if (!names.empty()) names += ", ";
    names.append(prefix).append(f.path);
  }
  return names;
}

}  // namespace dac::systems
