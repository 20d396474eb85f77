#include "io/interrupt_signals.h"

#include <signal.h>

#include <cstring>

namespace metrack::io {

namespace {

// Plain lock-free atomics: the only things a signal handler may touch here.
std::atomic<std::atomic<bool>*> g_flag{nullptr};
std::atomic<int> g_signal{0};
static_assert(std::atomic<bool>::is_always_lock_free);
static_assert(std::atomic<int>::is_always_lock_free);
static_assert(std::atomic<std::atomic<bool>*>::is_always_lock_free);

extern "C" void on_interrupt_signal(int signo) {
  g_signal.store(signo);
  if (std::atomic<bool>* flag = g_flag.load()) flag->store(true);
}

}  // namespace

void catch_interrupt_signals(std::atomic<bool>& flag) {
  g_flag.store(&flag);
  struct sigaction sa;
  std::memset(&sa, 0, sizeof sa);
  sa.sa_handler = on_interrupt_signal;
  sigemptyset(&sa.sa_mask);
  // Interrupted system calls resume: a write in progress finishes, and the
  // job notices the stop at its next check.
  sa.sa_flags = SA_RESTART;
  for (const int signo : {SIGINT, SIGTERM, SIGHUP}) {
    // A signal the caller chose to ignore stays ignored: `nohup metrack ...`
    // keeps running when the terminal closes, as does a background job that
    // the shell started with SIGINT ignored.
    struct sigaction old;
    if (::sigaction(signo, nullptr, &old) == 0 && old.sa_handler == SIG_IGN) continue;
    ::sigaction(signo, &sa, nullptr);
  }
}

int last_interrupt_signal() {
  return g_signal.load();
}

}  // namespace metrack::io
