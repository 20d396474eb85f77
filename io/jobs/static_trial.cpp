#include "io/jobs/static_trial.h"

#include "core/error.h"
#include "io/record/session_replay.h"
#include "io/session_h5/session_reader.h"

namespace metrack::io {

StaticTrial read_static_trial(const std::string& path, const Rig& walk_rig,
                              const SessionMetadata& walk_metadata, const std::string& walk_path,
                              const gait::KneePairs& knee_pairs) {
  const SessionReader reader(path);
  const Rig rig = session_rig(reader);  // the one session check (session_replay.h)
  StaticTrial out;
  out.path = path;
  out.created_utc = reader.created_utc();
  out.subject = reader.metadata().subject;
  out.task = reader.metadata().task;
  out.rig_fingerprint = rig_fingerprint(rig);
  out.frames = reader.frame_count();
  const std::string what = "static trial " + path + ": ";
  if (out.task != kStaticTask)
    throw Error(what + "its task is \"" + out.task + "\", not \"" + kStaticTask +
                "\" (record the subject standing still with --task static)");
  if (out.subject != walk_metadata.subject)
    throw Error(what + "subject \"" + out.subject + "\", but " + walk_path + " is of subject \"" +
                walk_metadata.subject + "\"");
  const std::string walk_fingerprint = rig_fingerprint(walk_rig);
  if (out.rig_fingerprint != walk_fingerprint)
    throw Error(what + "recorded with another rig (rig fingerprint " + out.rig_fingerprint +
                ") than " + walk_path + " (" + walk_fingerprint + ")");
  if (!reader.has_pose())
    throw Error(what + "holds no pose datasets (recorded before metrack 0.2)");
  const std::vector<std::vector<double>> rotations =
      reader.read_pose_rotations({knee_pairs.indices[0], knee_pairs.indices[1]});
  for (const gait::Leg leg : gait::kLegs) {
    const auto i = static_cast<std::size_t>(gait::index(leg));
    gait::LegKneeAngles& l = out.legs[i];
    l.leg = leg;
    const bool on_thigh = gait::actuator_on_thigh(rig, knee_pairs.indices[i]);
    try {
      // Smoothed as the walk's frames are (gait.cpp): the spread is then the
      // subject's motion, not the pose's noise.
      gait::neutral_from_static(
          l,
          gait::smoothed_rotations(rotations[i],
                                   reader.layout().sample_rate_hz / reader.layout().frame_size),
          on_thigh);
    } catch (const Error& e) {
      // The pose is only valid where the field matrix is close to a dipole's
      // (core/pose.h); a pair whose hardware errors keep it from that in
      // every frame has no orientation to refer to.
      out.warnings.push_back(what + e.what() + " (" + knee_pairs.names[i] +
                             "): no knee angles for that leg");
    }
  }
  if (out.legs[0].neutral_frames == 0 && out.legs[1].neutral_frames == 0)
    throw Error(what + "neither knee pair (" + knee_pairs.names[0] + ", " + knee_pairs.names[1] +
                ") has a frame with a valid pose rotation: no knee angles (the pose needs "
                "characterized sensors, docs/dev/knee-angles.md#requirements)");
  return out;
}

}  // namespace metrack::io
