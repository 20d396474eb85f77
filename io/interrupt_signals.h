#pragma once
// The signals that ask a metrack command to stop: SIGINT (Ctrl-C), SIGTERM
// (kill, timeout, systemd) and SIGHUP (the terminal closed). All three are
// treated alike: the handler only sets a flag, and the command turns the flag
// into the stop request every job honours (io/jobs/job.h), so a write in
// progress ends the way a cancel ends it: an OutputFile removes its
// temporary ".NAME.partial-PID-N" file and leaves the old file as it was, a
// recording closes its session with its end reason (nothing recorded is
// lost), and the command exits with status 130 ("interrupted").
//
// Without this, SIGTERM and SIGHUP would end the process at once (their
// default action) and leave a temporary file behind.
#include <atomic>

namespace metrack::io {

// Installs the handler for SIGINT, SIGTERM and SIGHUP (a signal that is
// ignored when the process starts, as nohup ignores SIGHUP, stays ignored). The handler is
// async-signal-safe: it stores the signal's number into `flag` (lock-free, see
// the static_assert in the .cpp) and does nothing else. Call once, from main()
// before any thread starts; `flag` must outlive the process (a global).
void catch_interrupt_signals(std::atomic<bool>& flag);

// The last interrupting signal that arrived (SIGINT, SIGTERM, SIGHUP), 0 if none.
int last_interrupt_signal();

}  // namespace metrack::io
