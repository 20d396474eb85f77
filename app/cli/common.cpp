#include "app/cli/common.h"

#include <atomic>
#include <chrono>
#include <cstdio>
#include <exception>
#include <memory>
#include <stop_token>
#include <thread>

#include "io/interrupt_signals.h"

namespace metrack::app {
namespace {

std::atomic<bool> g_interrupted{false};

// Ctrl-C, SIGTERM, SIGHUP: the signal handler only sets a flag
// (io/interrupt_signals.h); this thread turns it into the stop request every
// job honours (io/jobs/job.h).
std::stop_source g_stop;
std::jthread watch_interrupt() {
  return std::jthread([](std::stop_token done) {
    while (!done.stop_requested()) {
      if (g_interrupted.load()) g_stop.request_stop();
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  });
}

}  // namespace

int exit_code(Outcome outcome) {
  switch (outcome) {
    case Outcome::kOk:
      return 0;
    case Outcome::kInterrupted:
      return 130;
    case Outcome::kFailed:
      break;
  }
  return 1;
}

Outcome interrupted(const std::string& note) {
  if (note.empty())
    std::fprintf(stderr, "metrack: interrupted\n");
  else
    std::fprintf(stderr, "metrack: interrupted: %s\n", note.c_str());
  return Outcome::kInterrupted;
}

int run_selected(const Commands& commands) {
  const std::jthread interrupt_watch = watch_interrupt();
  Outcome outcome = Outcome::kFailed;
  try {
    for (const auto& [sub, command] : commands.list)
      if (sub->parsed()) {
        outcome = command();
        break;
      }
  } catch (const std::exception& e) {
    if (g_interrupted.load()) {
      outcome = interrupted(e.what());
    } else {
      std::fprintf(stderr, "metrack: error: %s\n", e.what());
      outcome = Outcome::kFailed;
    }
  }
  return exit_code(outcome);
}

void catch_interrupts() {
  io::catch_interrupt_signals(g_interrupted);
}

bool interrupt_requested() {
  return g_interrupted.load();
}

io::JobContext cli_job(const std::string& what) {
  auto last =
      std::make_shared<std::chrono::steady_clock::time_point>(std::chrono::steady_clock::now());
  return {g_stop.get_token(), [what, last](double fraction) {
            const auto now = std::chrono::steady_clock::now();
            if (now - *last > std::chrono::milliseconds(500) || fraction >= 1.0) {
              *last = now;
              std::fprintf(stderr, "%s: %3.0f%%\n", what.c_str(), 100.0 * fraction);
            }
          }};
}

}  // namespace metrack::app
