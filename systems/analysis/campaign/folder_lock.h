#pragma once
/// FolderLock — a campaign owns its output folder: an exclusive flock(2) on DIR/.campaign.lock,
/// held as long as the FolderLock lives. The kernel drops the lock when the process ends, however
/// it ends (kill -9 included), so a lock is never stale; the file itself stays.
///
/// The kernel lock is the truth; the file's content is information: one line of JSON naming the
/// holder, {"pid", "host", "started" (UTC, ISO 8601), "command" (its command line)}, written
/// once the lock is taken. A FolderLock on a folder that another one holds (another process, or
/// another FolderLock of this process: the lock belongs to the open file) throws
/// std::runtime_error naming the folder and the holder from that line. Reading it allows for a
/// holder that has the lock but has not written its line yet (or left a dead process's line
/// there): the reader waits up to a second for a line naming a live process of this host.

#include <filesystem>

namespace dac::campaign {

class FolderLock {
 public:
  /// Creates `dir` if needed and takes its lock; throws std::runtime_error if another holds it
  /// (naming the holder) or the lock cannot be taken (naming the file and the system's error).
  explicit FolderLock(const std::filesystem::path& dir);
  ~FolderLock();
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;

  /// DIR/.campaign.lock
  static std::filesystem::path FileIn(const std::filesystem::path& dir);

 private:
  int fd_ = -1;
};

}  // namespace dac::campaign
