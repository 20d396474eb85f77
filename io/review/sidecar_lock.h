#pragma once
// An exclusive flock(2) on ".NAME.lock" beside a review sidecar (the annotations, the stride
// event edits), held from reading the sidecar to renaming its new version into place, so that
// concurrent writers (processes or threads) follow one another. The lock file exists only
// while a writer runs: its holder removes it before unlocking, and a waiter that then gets the
// lock of a removed file sees that the name no longer leads to the file it locked and starts
// over. One left by a crash is simply locked and removed by the next writer.
#include <string>

namespace metrack::io {

class SidecarLock {
 public:
  // Waits up to 10 s for another writer; throws metrack::Error naming the sidecar and the
  // lock file when it cannot be created or locked, or is still held then.
  explicit SidecarLock(const std::string& sidecar);
  ~SidecarLock();
  SidecarLock(const SidecarLock&) = delete;
  SidecarLock& operator=(const SidecarLock&) = delete;

 private:
  std::string path_;
  int fd_ = -1;
};

}  // namespace metrack::io
