#pragma once
// Where the engine's writer thread puts a recording (an HDF5 session in
// practice, io/session_h5; a fake in the finalization tests).
//
// Lifecycle: constructed and opened by the caller before Engine::start();
// the writer thread then owns it: write() per frame, poll() after each frame
// (flushes when due; false = the recording must end, e.g. the disk is
// nearly full), device_health() and close(reason) once at the end. All calls from that one thread.
#include <string>

#include "core/pipeline.h"
#include "io/device/device.h"

namespace metrack::io {

class RecordTarget {
 public:
  virtual ~RecordTarget() = default;
  // One frame: its raw samples (frames x channels, interleaved) and, once the
  // window is full, its result (result.window_full false before that), and
  // the reference distance of each pair (NaN where the source has none).
  virtual void write(const float* raw, int frames, int channels, const FrameResult& result,
                     const std::vector<double>& reference_m) = 0;
  virtual void add_event(double time_s, const std::string& label) = 0;
  // Returns false (with a reason) when the recording cannot go on.
  virtual bool poll(std::string& why_not) = 0;
  // Once, just before close(), after the device stopped: what the device
  // reported about the run and the frames the engine dropped (overruns).
  virtual void device_health(const DeviceHealth& health, std::int64_t dropped_frames) {
    (void)health;
    (void)dropped_frames;
  }
  virtual void close(const std::string& end_reason) = 0;
};

}  // namespace metrack::io
