#pragma once
// SessionWriter: records one session into a new HDF5 file (layout in
// session_format.h and docs/user/formats/session-format.md).
//
// Lifecycle (in the spirit of Open Ephys' RecordEngine):
//   constructor [writer thread]   creates the file (never overwrites one),
//                                 writes rig, metadata and layout attributes,
//                                 creates every dataset, switches to SWMR.
//   recording   [writer thread]   append_raw() / append_frame() / add_event()
//                                 stage rows in memory (full chunks go to HDF5
//                                 at once); maybe_flush() after each block:
//                                 every flush_interval it writes the staged
//                                 rows, flushes datasets and file (and fsyncs),
//                                 and checks free disk space (every call).
//   close(reason) [writer thread, idempotent]  final flush, writes end_reason
//                                 into its attribute (created empty with the
//                                 file: SWMR allows no new objects), closes
//                                 the file. Empty end_reason = not closed.
//                                 After a write error, first shrinks every
//                                 dataset back to the last complete flush.
//   destructor                    close("aborted: writer destroyed without close()")
//                                 if close() was not called; never throws.
//
// Crash safety: whatever was flushed survives kill -9 (the kernel keeps the
// written pages) and, with fsync, a power loss; SessionReader opens such a
// file through SWMR read. With the default 500 ms flush interval a crash
// loses at most the last ~0.5 s of frames and ~0.6 s of raw samples (periodic
// flushes write raw samples in whole 0.1 s chunks, see flush_now).
//
// Thread notes: not thread safe. One writer belongs to one thread (the
// engine's writer thread); the frame path hands it results through a queue.
// Errors: every method except close(), the destructor and the counters
// throws metrack::Error naming the file (a failed write gives the system's
// reason, "disk full (No space left on device)", not HDF5's driver text); after a write error the writer
// accepts nothing but close(), which still leaves the rows flushed before the
// error readable. A frame of the wrong shape is rejected without that.
#include <chrono>
#include <cstdint>
#include <memory>
#include <string>

#include "io/session_h5/session_types.h"

namespace metrack::io {

class SessionWriter {
 public:
  struct Options {
    // A crash may lose at most one second; half of that leaves room for
    // the frame period between maybe_flush() calls and the flush itself.
    std::chrono::milliseconds flush_interval{500};
    // Below this much free space (after the rows staged in memory) the
    // recording ends cleanly with end_reason "disk full: ...". 0 = never check.
    std::uint64_t min_free_bytes = 64ull << 20;
    // fsync after each flush, so that a power loss, not only a crash, loses at
    // most the last interval. Costs a few ms per flush on a disk.
    bool fsync = true;
  };

  // Throws metrack::Error if the file exists or cannot be created, or if the
  // layout is unusable (no pairs, no coils, no channels with raw = true).
  SessionWriter(const std::string& path, const SessionLayout& layout,
                const SessionMetadata& metadata);
  SessionWriter(const std::string& path, const SessionLayout& layout,
                const SessionMetadata& metadata, Options options);
  ~SessionWriter();
  SessionWriter(const SessionWriter&) = delete;
  SessionWriter& operator=(const SessionWriter&) = delete;

  // --- while recording [writer thread] ---
  // `frames` sample instants of layout.input_channels interleaved floats.
  void append_raw(const float* interleaved, std::int64_t frames);
  void append_frame(const FrameRecord& frame);
  void add_event(double time_s, const std::string& label);
  // Flushes if flush_interval has passed since the last flush, and checks free
  // disk space. Returns false when the recording must end: free space fell
  // below min_free_bytes (the writer has then closed itself with end_reason
  // "disk full: ...") or the writer is closed. True otherwise.
  bool maybe_flush();
  // Writes every staged row (raw samples too, partial chunk included) and
  // flushes now.
  void flush();
  // The device's figures (group /device), written at close(); until then,
  // and if never called, the file says "not known".
  void set_device_stats(const SessionDeviceStats& stats);
  // Final flush, then close; writes end_reason. Idempotent (a second call does
  // nothing and returns the first call's result) and never throws. Returns
  // true when the file was closed cleanly with its end_reason; false after a
  // write error (e.g. ENOSPC), when the file holds what was flushed before it
  // and SessionReader opens it as recovered. close_error() says what failed.
  bool close(const std::string& end_reason);

  // --- any time [writer thread] ---
  const std::string& path() const;
  bool is_open() const;
  std::int64_t frames_written() const;      // appended (staged or on disk)
  std::int64_t raw_frames_written() const;  // sample instants appended
  std::int64_t frames_flushed() const;      // durable: survive a crash now
  std::int64_t raw_frames_flushed() const;  // (maybe_flush keeps a partial raw chunk back)
  std::int64_t events_written() const;
  std::uint64_t bytes_on_disk() const;
  const std::string& end_reason() const;   // empty until closed
  const std::string& close_error() const;  // empty unless close() failed

 private:
  struct State;
  std::unique_ptr<State> s_;
};

}  // namespace metrack::io
