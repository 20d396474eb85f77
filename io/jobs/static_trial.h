#pragma once
// A static trial (docs/dev/knee-angles.md#static-trial): a session of the subject
// standing still, recorded with the task "static", whose knee pairs' mean
// relative orientations are the neutral posture the knee angles are referred
// to. A walking session refers to it by path; nothing is written to either file.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/gait/knee_angles.h"
#include "core/gait/knee_pairs.h"
#include "core/rig.h"
#include "io/session_h5/session_types.h"

namespace metrack::io {

inline constexpr const char* kStaticTask = "static";
// A static trial whose knee-pair orientation spreads by more than this (RMS
// about its mean, after the 6 Hz smoothing) was not still: the knee angles
// get a warning. The pose's own noise stays below it: 1.4-2.4 deg on the
// simulator's noise-only hardware (docs/results/knee-angles.md).
inline constexpr double kStaticSpreadWarnDeg = 5.0;

struct StaticTrial {
  std::string path;
  std::string created_utc;  // identifies the recording
  std::string subject, task, rig_fingerprint;
  std::int64_t frames = 0;
  // neutral, neutral_spread_deg and neutral_frames of each leg (index(Leg));
  // neutral_frames 0 for a leg whose knee pair has no valid pose in any
  // frame (then that leg has no knee angles, and `warnings` says why).
  std::array<gait::LegKneeAngles, 2> legs;
  std::vector<std::string> warnings;
};

// Reads the static trial at `path` for a walking session of `walk_rig` and
// `walk_metadata` (named `walk_path` in messages) with its knee pairs. Throws
// metrack::Error naming the file and what differs: a task other than "static",
// another subject, another rig (rig_fingerprint), no pose datasets, no valid
// pose of either knee pair (one leg without: a warning).
StaticTrial read_static_trial(const std::string& path, const Rig& walk_rig,
                              const SessionMetadata& walk_metadata, const std::string& walk_path,
                              const gait::KneePairs& knee_pairs);

}  // namespace metrack::io
