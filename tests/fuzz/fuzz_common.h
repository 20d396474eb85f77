#pragma once
// Shared by the fuzz targets (tests/fuzz/fuzz_<name>.cpp): the per-process
// temporary file the file readers open, and the error contract every target
// checks.
//
// The contract (notes/style: errors that say where): bad input is reported as
// a metrack::Error whose message names the file. A target therefore catches
// metrack::Error only, and traps when the message lacks the origin; any other
// exception escapes LLVMFuzzerTestOneInput, which ends the process in
// std::terminate with the throw site still on the stack (a finding).
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "core/error.h"

namespace metrack::fuzz {

// One file per process and target, overwritten by every input and removed at
// exit: /dev/shm (no disk wear at ~10^4 writes/s) when it exists, else $TMPDIR.
class TempInput {
 public:
  explicit TempInput(const char* name_and_ext) {
    std::string dir = "/dev/shm";
    if (access(dir.c_str(), W_OK) != 0) {
      const char* tmp = std::getenv("TMPDIR");
      dir = tmp && *tmp ? tmp : "/tmp";
    }
    path_ = dir + "/metrack-fuzz-" + std::to_string(getpid()) + "-" + name_and_ext;
  }
  ~TempInput() { std::remove(path_.c_str()); }
  TempInput(const TempInput&) = delete;
  TempInput& operator=(const TempInput&) = delete;

  // Writes the input; aborts if it cannot (an environment problem, which must
  // not pass for a finding-free run).
  const std::string& write(const std::uint8_t* data, std::size_t size) const {
    std::FILE* f = std::fopen(path_.c_str(), "wb");
    if (!f || (size > 0 && std::fwrite(data, 1, size, f) != size) || std::fclose(f) != 0) {
      std::fprintf(stderr, "fuzz: cannot write %s\n", path_.c_str());
      std::abort();
    }
    return path_;
  }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

// A function-local static: destroyed (file removed) by exit(), which libFuzzer
// calls at the end of a run; a crash leaves the file behind in /dev/shm.
inline const TempInput& temp_input(const char* name_and_ext) {
  static const TempInput input(name_and_ext);
  return input;
}

// METRACK_FUZZ_VERBOSE=1 prints every caught message to stderr (to see what
// the inputs of a corpus exercise); quiet otherwise.
inline bool verbose() {
  static const bool on = [] {
    const char* v = std::getenv("METRACK_FUZZ_VERBOSE");
    return v && *v && *v != '0';
  }();
  return on;
}

// The error contract: the message names `origin`.
inline void check_names_origin(const metrack::Error& e, const std::string& origin) {
  const std::string msg = e.what();
  if (verbose()) std::fprintf(stderr, "fuzz: metrack::Error: %s\n", msg.c_str());
  if (msg.find(origin) == std::string::npos) {
    std::fprintf(stderr, "fuzz: metrack::Error does not name the file \"%s\": %s\n",
                 origin.c_str(), msg.c_str());
    __builtin_trap();
  }
}

}  // namespace metrack::fuzz
