#include "io/review/sidecar_lock.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <thread>

#include "core/error.h"

namespace metrack::io {

namespace {
// How long a writer waits for another one to finish (each takes milliseconds).
constexpr auto kLockWait = std::chrono::seconds(10);
}  // namespace

SidecarLock::SidecarLock(const std::string& sidecar) {
  const std::filesystem::path p(sidecar);
  path_ = (p.parent_path() / ("." + p.filename().string() + ".lock")).string();
  const auto until = std::chrono::steady_clock::now() + kLockWait;
  while (true) {
    fd_ = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC | O_NOFOLLOW, 0666);
    if (fd_ < 0)
      throw Error(sidecar + ": cannot create the lock file " + path_ + " (" +
                  std::strerror(errno) + ")");
    if (::flock(fd_, LOCK_EX | LOCK_NB) == 0) {
      struct stat held {
      }, named{};
      if (::fstat(fd_, &held) == 0 && ::stat(path_.c_str(), &named) == 0 &&
          held.st_dev == named.st_dev && held.st_ino == named.st_ino)
        return;  // the lock of the file that the name leads to
    } else if (errno != EWOULDBLOCK && errno != EINTR) {
      const int e = errno;
      ::close(fd_);
      throw Error(sidecar + ": cannot lock " + path_ + " (" + std::strerror(e) + ")");
    }
    ::close(fd_);
    fd_ = -1;
    if (std::chrono::steady_clock::now() > until)
      throw Error(sidecar + ": another program has been writing it for " +
                  std::to_string(kLockWait.count()) + " s (it holds " + path_ + "); try again");
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
}

SidecarLock::~SidecarLock() {
  ::unlink(path_.c_str());  // before unlocking: see the class comment
  ::close(fd_);
}

}  // namespace metrack::io
