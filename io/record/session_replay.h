#pragma once
// Replay of a recorded HDF5 session's raw samples as a device, with the
// reference distances the session recorded (docs/dev/architecture.md#data-flow). Sessions recorded
// with --no-raw cannot be replayed: the constructor says so.
//
// Lifecycle: as ReplayDevice (device.h). The session file stays open for
// reading until the device is destroyed.
#include <memory>
#include <string>
#include <vector>

#include "core/rig.h"
#include "io/device/replay_device.h"
#include "io/session_h5/session_reader.h"

namespace metrack::io {

// Throws metrack::Error naming the file when the session has no raw samples
// ("... nothing to <purpose>").
void require_raw_samples(const SessionReader& reader, const std::string& purpose);
// The rig the session was recorded with (its /rig_json), validated: the
// JSON half of the one session check (SessionReader's constructor is the
// other). Every command that reads a session calls it before computing
// anything: /rig_json is a valid rig whose pair names, sample rate, frame
// size, coil and input-channel counts are the root attributes', and
// /calibration_json, when present, is a valid calibration. Throws
// metrack::Error naming the file, the dataset or attribute and both values.
Rig session_rig(const SessionReader& reader);

class SessionReplayDevice final : public ReplayDevice {
 public:
  // Throws metrack::Error naming the file when it is no session, is damaged
  // or holds no raw samples.
  SessionReplayDevice(const std::string& path, ReplayOptions options);

  // The rig the session was recorded with (its /rig_json).
  const Rig& rig() const { return rig_; }
  const SessionReader& reader() const { return *reader_; }

  bool reference_distances_m(double t_s, std::vector<double>& out) const override;

 private:
  SessionReplayDevice(std::shared_ptr<SessionReader> reader, ReplayOptions options);
  std::shared_ptr<SessionReader> reader_;
  Rig rig_;
  std::vector<std::vector<double>> reference_m_;  // [pair][frame]
  bool has_reference_ = false;
};

}  // namespace metrack::io
