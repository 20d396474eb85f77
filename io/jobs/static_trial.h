#pragma once
// A static trial (docs/dev/knee-angles.md#static-trial): a session of the subject
// standing still, recorded with the task "static", whose knee pairs' mean
// relative orientations are the neutral posture the knee angles are referred
// to. A walking session refers to it by path; nothing is written to either file.
#include <array>
#include <cstdint>
#include <string>

#include "core/gait/knee_angles.h"
#include "core/gait/knee_pairs.h"
#include "core/rig.h"
#include "io/session_h5/session_types.h"

namespace metrack::io {

inline constexpr const char* kStaticTask = "static";
// A static trial whose knee-pair orientation spreads by more than this (RMS
// about its mean) was not still: the knee angles get a warning.
inline constexpr double kStaticSpreadWarnDeg = 2.0;

struct StaticTrial {
  std::string path;
  std::string created_utc;  // identifies the recording
  std::string subject, task, rig_fingerprint;
  std::int64_t frames = 0;
  // neutral, neutral_spread_deg and neutral_frames of each leg (index(Leg)).
  std::array<gait::LegKneeAngles, 2> legs;
};

// Reads the static trial at `path` for a walking session of `walk_rig` and
// `walk_metadata` (named `walk_path` in messages) with its knee pairs. Throws
// metrack::Error naming the file and what differs: a task other than "static",
// another subject, another rig (rig_fingerprint), no pose datasets, a knee
// pair without a valid pose.
StaticTrial read_static_trial(const std::string& path, const Rig& walk_rig,
                              const SessionMetadata& walk_metadata, const std::string& walk_path,
                              const gait::KneePairs& knee_pairs);

}  // namespace metrack::io
