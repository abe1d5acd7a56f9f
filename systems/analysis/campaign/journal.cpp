#include "dac/systems/analysis/campaign/journal.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

namespace dac::campaign {

namespace {
std::string Errno() { return std::strerror(errno); }
}  // namespace

Journal::Journal(std::filesystem::path path, const nlohmann::json& header, Mode mode)
    : path_(std::move(path)) {
  namespace fs = std::filesystem;
  const std::string name = path_.string();
  const std::string header_line = header.dump();
  const bool exists = fs::exists(path_);
  if (exists && mode == Mode::kCreate) {
    throw std::runtime_error("journal '" + name +
                             "' exists (a campaign ran into this folder): --resume to go on "
                             "with it, --force to start over");
  }
  std::string text;
  if (exists && mode == Mode::kResume) {
    std::ifstream in(path_, std::ios::binary);
    if (!in) throw std::runtime_error("cannot read the journal '" + name + "'");
    std::ostringstream s;
    s << in.rdbuf();
    text = s.str();
  }
  // Complete lines only: whatever follows the last newline is a torn write.
  const std::size_t complete = text.rfind('\n') == std::string::npos ? 0 : text.rfind('\n') + 1;
  torn_ = complete < text.size();
  bool has_header = false;
  std::set<std::size_t> seen;
  std::size_t begin = 0;
  int line_number = 0;
  while (begin < complete) {
    const std::size_t end = text.find('\n', begin);
    const std::string line = text.substr(begin, end - begin);
    begin = end + 1;
    ++line_number;
    if (line_number == 1) {
      nlohmann::json h;
      try {
        h = nlohmann::json::parse(line);
      } catch (const nlohmann::json::parse_error&) {
        throw std::runtime_error("journal '" + name + "' line 1: not a campaign journal header");
      }
      if (h != header) {
        throw std::runtime_error(
            "journal '" + name +
            "' belongs to a different campaign (its header differs from this spec's: the spec "
            "changed since it was written); --force to start over");
      }
      has_header = true;
      continue;
    }
    RunResult r;
    try {
      r = RunResult::Decode(line);
    } catch (const std::exception& e) {
      throw std::runtime_error("journal '" + name + "' line " + std::to_string(line_number) + ": " +
                               e.what());
    }
    if (seen.insert(r.index).second) finished_.push_back(std::move(r));
  }

  const int flags = O_WRONLY | O_CREAT | O_CLOEXEC | (mode == Mode::kResume ? 0 : O_TRUNC);
  fd_ = ::open(name.c_str(), flags, 0644);
  if (fd_ < 0) throw std::runtime_error("cannot open the journal '" + name + "': " + Errno());
  if (mode == Mode::kResume) {
    // Cut off a torn tail (and anything of a file without a complete header), then append.
    const off_t keep = has_header ? static_cast<off_t>(complete) : 0;
    if (::ftruncate(fd_, keep) != 0 || ::lseek(fd_, keep, SEEK_SET) < 0) {
      const std::string error = Errno();
      ::close(fd_);
      throw std::runtime_error("cannot truncate the journal '" + name + "': " + error);
    }
  }
  if (!has_header) WriteLine(header_line);
}

Journal::~Journal() {
  if (fd_ >= 0) ::close(fd_);
}

void Journal::WriteLine(const std::string& line) {
  const std::string data = line + '\n';
  std::size_t done = 0;
  while (done < data.size()) {
    const ssize_t n = ::write(fd_, data.data() + done, data.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw std::runtime_error("writing the journal '" + path_.string() + "' failed: " + Errno());
    }
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd_) != 0) {
    throw std::runtime_error("fsync of the journal '" + path_.string() + "' failed: " + Errno());
  }
}

void Journal::Append(const RunResult& result) { WriteLine(result.Encode()); }

}  // namespace dac::campaign
