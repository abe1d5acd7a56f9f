#pragma once
// Test support: headless Chromium for the viewer's tests, software WebGL (SwiftShader), a fresh
// profile per run, no network of its own. DAC_CHROMIUM is the browser CMake found (the tests
// that include this are only registered when it did). Each browser runs in its own process
// group; the test process is made a child subreaper, so the browser's own children, orphaned
// when it dies, become the test's children (not init's, which may never reap them): Kill(),
// Wait() and the destructor end the whole group and its crash handlers and reap every one of
// them (no zombie and no browser process outlives its test).
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/prctl.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <system_error>
#include <thread>
#include <vector>

#include "systems/visualization/test_output_dir.h"

#ifndef DAC_CHROMIUM
#error "DAC_CHROMIUM (the path of the chromium CMake found) is not defined for this test"
#endif

extern char** environ;

namespace dac::visualization::testing {

inline constexpr const char* kChromium = DAC_CHROMIUM;

inline std::vector<std::string> ChromiumArgs(const std::filesystem::path& profile) {
  return {kChromium,
          "--headless=new",
          "--use-angle=swiftshader",
          "--enable-unsafe-swiftshader",
          "--no-sandbox",
          "--no-first-run",
          "--disable-background-networking",
          "--disable-component-update",
          "--disable-sync",
          "--disable-quic",
          "--disable-gpu-sandbox",
          "--hide-scrollbars",
          "--user-data-dir=" + profile.string()};
}

/// One Chromium process (and its children), writing its output to `log`.
class Chromium {
 public:
  Chromium(std::vector<std::string> extra_args, const std::string& url,
           const std::filesystem::path& work_dir) {
    std::vector<std::string> args = ChromiumArgs(work_dir / "profile");
    args.insert(args.end(), extra_args.begin(), extra_args.end());
    args.push_back(url);
    log_ = work_dir / "chromium.log";
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 1, log_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&actions, 1, 2);
    posix_spawnattr_t attr;
    posix_spawnattr_init(&attr);
    posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP);
    posix_spawnattr_setpgroup(&attr, 0);
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    // The browser's descendants, orphaned, are re-parented to this process (not to an init
    // that may never reap them), so that KillGroup can reap them.
    prctl(PR_SET_CHILD_SUBREAPER, 1);
    if (posix_spawn(&pid_, kChromium, &actions, &attr, argv.data(), environ) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&actions);
    posix_spawnattr_destroy(&attr);
  }
  ~Chromium() { Kill(); }
  Chromium(const Chromium&) = delete;
  Chromium& operator=(const Chromium&) = delete;

  bool started() const { return pid_ > 0; }

  /// Waits up to `timeout_s` for the browser to exit by itself; true if it did. Either way,
  /// what is left of its process group is killed and reaped.
  bool Wait(double timeout_s) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    bool exited = pid_ <= 0;
    while (!exited) {
      int status = 0;
      const pid_t r = waitpid(pid_, &status, WNOHANG);
      if (r == pid_ || (r < 0 && errno == ECHILD)) {
        exited = true;
        break;
      }
      if (std::chrono::steady_clock::now() > end) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    KillGroup(exited);
    return exited;
  }

  /// Ends the browser's process group and reaps all of it.
  void Kill() { KillGroup(false); }

  std::string Log() const {
    std::ifstream in(log_);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }

 private:
  // This process's children that belong to the browser: those in its process group, and the
  // crash handlers (chrome_crashpad_handler leaves the group and double-forks; orphaned, it is
  // re-parented here). From /proc/<pid>/stat: "pid (comm) state ppid pgrp ...".
  static std::vector<pid_t> BrowserChildren(pid_t group) {
    std::vector<pid_t> children;
    const pid_t self = getpid();
    std::error_code ec;
    for (const auto& entry : std::filesystem::directory_iterator("/proc", ec)) {
      const std::string name = entry.path().filename().string();
      if (name.empty() || name.find_first_not_of("0123456789") != std::string::npos) continue;
      std::ifstream in(entry.path() / "stat");
      std::string stat;
      std::getline(in, stat);
      const std::size_t open = stat.find('('), close = stat.rfind(')');
      if (open == std::string::npos || close == std::string::npos || close < open) continue;
      const std::string comm = stat.substr(open + 1, close - open - 1);
      std::istringstream rest(stat.substr(close + 1));
      char state = 0;
      long ppid = 0, pgrp = 0;
      if (!(rest >> state >> ppid >> pgrp) || ppid != self) continue;
      if (pgrp == group || comm.rfind("chrome_crashpad", 0) == 0) {
        children.push_back(static_cast<pid_t>(std::stol(name)));
      }
    }
    return children;
  }

  // SIGKILL to the whole group (and to the crash handlers outside it), then reap the browser
  // (unless `reaped`) and every one of them that is or becomes this process's child, until none
  // is left (bounded: a process another parent has not reaped yet is left after 5 s).
  void KillGroup(bool reaped) {
    if (pid_ <= 0) return;
    const pid_t group = pid_;
    ::kill(-group, SIGKILL);
    if (!reaped) {
      int status = 0;
      while (waitpid(group, &status, 0) < 0 && errno == EINTR) {
      }
    }
    const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    while (true) {
      int status = 0;
      while (waitpid(-group, &status, WNOHANG) > 0) {
      }
      const std::vector<pid_t> children = BrowserChildren(group);
      for (const pid_t child : children) {
        ::kill(child, SIGKILL);
        waitpid(child, &status, 0);
      }
      const bool group_gone = ::kill(-group, 0) != 0 && errno == ESRCH;
      if ((group_gone && children.empty()) || std::chrono::steady_clock::now() > end) break;
      ::kill(-group, SIGKILL);
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    pid_ = -1;
  }

  pid_t pid_ = -1;  // also the process group's id
  std::filesystem::path log_;
};

/// The browser's log without its D-Bus complaints (a container has no bus; they come at every
/// start and would bury what matters).
inline std::string WithoutBusNoise(const std::string& log) {
  std::istringstream in(log);
  std::string line, kept;
  while (std::getline(in, line)) {
    if (line.find("dbus/") == std::string::npos) kept += line + "\n";
  }
  return kept;
}

/// Chromium's --dump-dom of `url` after `virtual_time_ms` of virtual time (bounded by
/// `timeout_s` of wall time); empty if it did not finish. A browser that exits without having
/// written a document (it died at start-up: its GPU process, its zygote) is started afresh, up to
/// `attempts` times in all; a document, whatever it holds, is returned as it is. The result is the
/// browser's output (its log lines, then the document).
inline std::string DumpDom(const std::string& url, const std::filesystem::path& work_dir,
                           int virtual_time_ms = 5000, double timeout_s = 60, int attempts = 3) {
  std::string log;
  for (int attempt = 0; attempt < attempts; ++attempt) {
    Chromium c({"--dump-dom", "--virtual-time-budget=" + std::to_string(virtual_time_ms)}, url,
               work_dir);
    if (!c.Wait(timeout_s)) return "";
    // --dump-dom writes the DOM to stdout, which is the log.
    log = c.Log();
    if (log.find("</html>") != std::string::npos) break;
    std::fprintf(stderr, "chromium wrote no document (attempt %d of %d):\n%s\n", attempt + 1,
                 attempts, WithoutBusNoise(log).c_str());
  }
  return log;
}

/// A screenshot of `url` (width × height) into `png`; true if the file was written. A browser
/// that exits without writing it is started afresh, up to `attempts` times in all.
inline bool Screenshot(const std::string& url, const std::filesystem::path& png,
                       const std::filesystem::path& work_dir, int width = 1280, int height = 800,
                       int virtual_time_ms = 4000, double timeout_s = 60, int attempts = 3) {
  for (int attempt = 0; attempt < attempts; ++attempt) {
    std::filesystem::remove(png);
    Chromium c({"--screenshot=" + png.string(),
                "--window-size=" + std::to_string(width) + "," + std::to_string(height),
                "--virtual-time-budget=" + std::to_string(virtual_time_ms)},
               url, work_dir);
    if (!c.Wait(timeout_s)) return false;
    if (std::filesystem::exists(png) && std::filesystem::file_size(png) > 0) return true;
    std::fprintf(stderr, "chromium wrote no screenshot (attempt %d of %d):\n%s\n", attempt + 1,
                 attempts, WithoutBusNoise(c.Log()).c_str());
  }
  return false;
}

/// The text of <pre id="dac-test-report">…</pre> in a dumped DOM (HTML entities of JSON text
/// undone), or "".
inline std::string TestReportFromDom(const std::string& dom) {
  const std::string open = "<pre id=\"dac-test-report\"";
  const std::size_t at = dom.find(open);
  if (at == std::string::npos) return "";
  const std::size_t begin = dom.find('>', at);
  const std::size_t end = dom.find("</pre>", at);
  if (begin == std::string::npos || end == std::string::npos || end < begin) return "";
  std::string s = dom.substr(begin + 1, end - begin - 1);
  for (const auto& [from, to] : std::vector<std::pair<std::string, std::string>>{
           {"&quot;", "\""}, {"&lt;", "<"}, {"&gt;", ">"}, {"&amp;", "&"}}) {
    for (std::size_t i = s.find(from); i != std::string::npos; i = s.find(from, i + 1)) {
      s.replace(i, from.size(), to);
    }
  }
  return s;
}

}  // namespace dac::visualization::testing
