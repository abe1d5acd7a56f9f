#pragma once
/// Journal — the campaign's append-only record, DIR/<name>.journal: a header line (the campaign
/// it belongs to, as JSON), then one encoded RunResult per finished run (RunResult::Encode),
/// each line written with one write(2) and fsync'd before the next run is reported. A campaign
/// stopped at any point (Ctrl-C, kill -9, power) resumes from it: every complete line is a
/// finished run; a last line without its newline (torn by the stop) is ignored and cut off
/// before appending.
///
/// Open modes: kCreate (the file must not exist: an existing journal is an error naming it,
/// telling --resume or --force), kResume (read it; a missing file starts a new one), kOverwrite
/// (start over). On resume the header must match this campaign's (else an error naming the
/// journal: its spec changed); a malformed complete line is an error naming the file and line.
///
/// A journal has one writer: RunCampaign opens it only while it holds the folder's lock
/// (folder_lock.h).

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "dac/systems/analysis/campaign/engine.h"

namespace dac::campaign {

class Journal {
 public:
  enum class Mode { kCreate, kResume, kOverwrite };

  Journal(std::filesystem::path path, const nlohmann::json& header, Mode mode);
  ~Journal();
  Journal(const Journal&) = delete;
  Journal& operator=(const Journal&) = delete;

  /// The runs the file held when opened (kResume), in file order, first record of an index.
  const std::vector<RunResult>& finished() const { return finished_; }
  /// True if a torn last line was found (and cut off) when opening.
  bool had_torn_line() const { return torn_; }
  /// Appends one line and fsyncs; throws std::runtime_error naming the file on failure.
  void Append(const RunResult& result);
  const std::filesystem::path& path() const { return path_; }

 private:
  void WriteLine(const std::string& line);

  std::filesystem::path path_;
  int fd_ = -1;
  std::vector<RunResult> finished_;
  bool torn_ = false;
};

}  // namespace dac::campaign
