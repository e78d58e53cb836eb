// One daemon per state directory: two that shared one would overwrite each other's state
// files. The lock is an flock(2) on STATE_DIR/.lock, held for the process's lifetime (the
// kernel releases it when the process ends, however it ends); the file holds the holder's pid
// for the message the next one prints.
#pragma once

#include <filesystem>

namespace imucal::daemon {

class StateDirLock {
 public:
  // Creates the directory if needed and takes the lock. Throws std::runtime_error naming the
  // directory, and the holder's pid when another process holds it.
  explicit StateDirLock(const std::filesystem::path& state_dir);
  ~StateDirLock();
  StateDirLock(const StateDirLock&) = delete;
  StateDirLock& operator=(const StateDirLock&) = delete;

 private:
  int fd_ = -1;
};

}  // namespace imucal::daemon
