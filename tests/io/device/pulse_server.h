#pragma once
// A private PulseAudio server for one test (tests/support/pulse_loopback.sh):
// started in the constructor with its own XDG_RUNTIME_DIR under /tmp, stopped
// by PID in the destructor - also when the test fails. The script's watcher
// stops it if this process dies without running the destructor.
//
// The constructor points this process's environment at the server, so it must
// run before the first PortAudio session of the process (PortAudio and ALSA
// read the environment when they start).
//
// Lifecycle: construct (starts or reports unavailable) -> tests -> destroy.
#include <stdlib.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#ifndef METRACK_PULSE_LOOPBACK_SCRIPT
#error "METRACK_PULSE_LOOPBACK_SCRIPT must name tests/support/pulse_loopback.sh"
#endif

namespace metrack::test {

class PulseLoopbackServer {
 public:
  explicit PulseLoopbackServer(int channels = 24) {
    char tmpl[] = "/tmp/metrack-pulse-XXXXXX";
    if (mkdtemp(tmpl) == nullptr) {
      problem_ = "mkdtemp failed";
      return;
    }
    dir_ = tmpl;
    const std::string cmd = std::string("'") + METRACK_PULSE_LOOPBACK_SCRIPT + "' start '" +
                            dir_.string() + "' " + std::to_string(channels) + " " +
                            std::to_string(getpid());
    const int status = std::system(cmd.c_str());
    const int rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    if (rc == 77) {
      unavailable_ = true;
      problem_ = "pulseaudio is not installed";
      return;
    }
    if (rc != 0) {
      problem_ = "pulse_loopback.sh start failed with " + std::to_string(rc);
      return;
    }
    setenv("XDG_RUNTIME_DIR", dir_.c_str(), 1);
    setenv("XDG_CONFIG_HOME", dir_.c_str(), 1);
    setenv("PULSE_SERVER", ("unix:" + (dir_ / "pulse" / "native").string()).c_str(), 1);
    unsetenv("PULSE_SINK");
    unsetenv("PULSE_SOURCE");
    running_ = true;
  }

  ~PulseLoopbackServer() {
    if (dir_.empty()) return;
    const std::string cmd =
        std::string("'") + METRACK_PULSE_LOOPBACK_SCRIPT + "' stop '" + dir_.string() + "'";
    [[maybe_unused]] const int rc = std::system(cmd.c_str());
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }

  PulseLoopbackServer(const PulseLoopbackServer&) = delete;
  PulseLoopbackServer& operator=(const PulseLoopbackServer&) = delete;

  bool running() const { return running_; }
  // Not installed: the test skips. Anything else that kept it from running fails.
  bool unavailable() const { return unavailable_; }
  const std::string& problem() const { return problem_; }
  const std::filesystem::path& dir() const { return dir_; }

  // Kills the server abruptly (a device that goes away mid-run).
  void kill_server() {
    std::ifstream f(dir_ / "daemon.pid");
    pid_t pid = 0;
    if (f >> pid && pid > 0) ::kill(pid, SIGKILL);
  }

 private:
  std::filesystem::path dir_;
  bool running_ = false;
  bool unavailable_ = false;
  std::string problem_;
};

}  // namespace metrack::test
