#include "dac/systems/analysis/campaign/folder_lock.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <ctime>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

namespace dac::campaign {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string Errno() { return std::strerror(errno); }

std::string HostName() {
  char name[256] = {0};
  if (::gethostname(name, sizeof name - 1) != 0) return "unknown";
  return name;
}

std::string UtcNow() {
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  ::gmtime_r(&now, &utc);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", &utc);
  return text;
}

// This process's command line (/proc/self/cmdline: arguments separated by NULs).
std::string CommandLine() {
  std::ifstream in("/proc/self/cmdline", std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  std::string line = s.str();
  while (!line.empty() && line.back() == '\0') line.pop_back();
  for (char& c : line) {
    if (c == '\0') c = ' ';
  }
  return line;
}

std::string ReadText(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// A field of the holder's line as text ("?" if it is missing).
std::string Field(const json& holder, const char* key) {
  if (!holder.contains(key)) return "?";
  const json& v = holder[key];
  return v.is_string() ? v.get<std::string>() : v.dump();
}

// The holder's line, if it is complete and names a process that is alive (or on another host,
// where that cannot be told).
bool Plausible(const json& holder) {
  if (!holder.is_object() || !holder.contains("pid") || !holder["pid"].is_number_integer()) {
    return false;
  }
  if (Field(holder, "host") != HostName()) return true;
  const auto pid = holder["pid"].get<pid_t>();
  return pid > 0 && (::kill(pid, 0) == 0 || errno == EPERM);
}

// Who holds the lock, as a phrase: "pid 123 on host h, started 2026-…Z: dac_campaign …".
std::string Holder(const fs::path& file) {
  std::string text;
  json holder;
  for (int attempt = 0; attempt < 50; ++attempt) {
    text = ReadText(file);
    holder = json::parse(text, nullptr, false);
    if (!text.empty() && text.back() == '\n' && Plausible(holder)) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  if (!holder.is_object() || !holder.contains("pid")) {
    return "a process that has not written its details into '" + file.string() + "' (it holds: '" +
           text + "')";
  }
  std::ostringstream s;
  s << "pid " << Field(holder, "pid") << " on host " << Field(holder, "host") << ", started "
    << Field(holder, "started") << ": " << Field(holder, "command");
  if (!Plausible(holder)) s << " (that process is gone: the holder has not written its details)";
  return s.str();
}

}  // namespace

fs::path FolderLock::FileIn(const fs::path& dir) { return dir / ".campaign.lock"; }

FolderLock::FolderLock(const fs::path& dir) {
  fs::create_directories(dir);
  const fs::path file = FileIn(dir);
  fd_ = ::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw std::runtime_error("cannot open the lock '" + file.string() + "': " + Errno());
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int error = errno;
    ::close(fd_);
    fd_ = -1;
    if (error != EWOULDBLOCK) {
      throw std::runtime_error("cannot lock '" + file.string() + "': " + std::strerror(error));
    }
    throw std::runtime_error("the folder '" + dir.string() + "' is in use by another campaign, " +
                             Holder(file) + " (it holds the lock on '" + file.string() +
                             "'; one campaign per folder at a time)");
  }
  const std::string line = json{{"pid", ::getpid()},
                                {"host", HostName()},
                                {"started", UtcNow()},
                                {"command", CommandLine()}}
                               .dump(-1, ' ', false, json::error_handler_t::replace) +
                           "\n";
  if (::ftruncate(fd_, 0) != 0 ||
      ::pwrite(fd_, line.data(), line.size(), 0) != static_cast<ssize_t>(line.size())) {
    const std::string error = Errno();
    ::close(fd_);
    throw std::runtime_error("cannot write the lock '" + file.string() + "': " + error);
  }
}

FolderLock::~FolderLock() {
  if (fd_ >= 0) ::close(fd_);  // releases the lock; the file and its line stay
}

}  // namespace dac::campaign
