// QuietStderr (io/device/device_list.h): while one exists, what the process
// writes to stderr (PortAudio's own "Expression 'ret' failed in ...
// pa_linux_alsa.c" lines, written with fprintf(stderr)) goes nowhere;
// afterwards stderr is the same file as before. METRACK_AUDIO_DEBUG=1 keeps it.
#include <fcntl.h>
#include <stdlib.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>

#include "io/device/device_list.h"
#include "tests/support/temp_dir.h"

namespace metrack::io {
namespace {

// Runs `body` with fd 2 pointed at a file; returns what reached it.
template <typename Body>
std::string stderr_of(const std::string& path, Body&& body) {
  std::fflush(stderr);
  const int saved = ::dup(2);
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
  ::dup2(fd, 2);
  ::close(fd);
  body();
  std::fflush(stderr);
  ::dup2(saved, 2);
  ::close(saved);
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), {}};
}

void print(const char* what) {
  std::fprintf(stderr, "%s\n", what);
  std::fflush(stderr);
}

TEST(QuietStderr, SilencesStderrWhileItLivesAndRestoresIt) {
  test::TempDir dir;
  unsetenv("METRACK_AUDIO_DEBUG");
  const std::string got = stderr_of(dir.file("err.txt"), [] {
    print("before");
    {
      const QuietStderr quiet;
      print("Expression 'ret' failed in 'src/hostapi/alsa/pa_linux_alsa.c', line: 1736");
      {
        const QuietStderr nested;
        print("nested");
      }
      print("still quiet");
    }
    print("after");
  });
  EXPECT_EQ(got, "before\nafter\n");
}

TEST(QuietStderr, AudioDebugKeepsStderr) {
  test::TempDir dir;
  setenv("METRACK_AUDIO_DEBUG", "1", 1);
  const std::string got = stderr_of(dir.file("err.txt"), [] {
    const QuietStderr quiet;
    print("kept");
  });
  unsetenv("METRACK_AUDIO_DEBUG");
  EXPECT_EQ(got, "kept\n");
}

}  // namespace
}  // namespace metrack::io
