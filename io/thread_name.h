#pragma once
// Names the calling thread (Linux: at most 15 characters), so that top -H,
// perf and packaging/measure-live-cpu.sh show which of metrack's threads
// spends the CPU.
#include <pthread.h>

namespace metrack::io {

inline void name_this_thread(const char* name) {
  (void)pthread_setname_np(pthread_self(), name);
}

}  // namespace metrack::io
