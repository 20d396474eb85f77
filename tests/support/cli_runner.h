#pragma once
// Runs the metrack command line (METRACK_CLI, set by CMake) and captures its
// output and exit code, as a user's shell would see them.
#include <array>
#include <cstdio>
#include <string>

#include <sys/wait.h>

namespace metrack::test {

struct CommandResult {
  int exit_code = -1;
  std::string output;  // stdout and stderr
};

// Any command line, through the shell (e.g. python3 with h5py).
inline CommandResult run_program(const std::string& command_line) {
  CommandResult r;
  const std::string cmd = command_line + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), buf.size(), p)) r.output += buf.data();
  const int status = pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

#ifdef METRACK_CLI
inline CommandResult run(const std::string& args) {
  return run_program(std::string(METRACK_CLI) + " " + args);
}
#endif

}  // namespace metrack::test
