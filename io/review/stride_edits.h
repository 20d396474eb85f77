#pragma once
// Stride events edited by hand while reviewing a session (core/gait/stride_edits.h,
// docs/user/formats/stride-edits.md, docs/dev/decisions/0047-stride-event-edits.md). As the
// annotations (annotations.h) they never touch the recording: they live in a sidecar beside it,
//
//   walk.h5  ->  walk.h5.stride-edits.json
//
// format "metrack-stride-edits/1": the session it belongs to (file name and created_utc) and
// the edits in the order they were made, each with its leg. Gait analysis applies them in that
// order to the events it detects. Writing rewrites the sidecar through an OutputFile (a
// temporary name, then a rename) under the SidecarLock, so a crash leaves the old sidecar or
// the new one; the earlier edits are kept unchanged, except that remove_last_stride_edits
// takes edits off the end (undo). A sidecar of another recording, a damaged one, one that is
// not a regular file or is over 16 MB is refused by name. A session without a sidecar has no
// edits (every session written before the sidecar existed reads as before).
#include <array>
#include <string>
#include <utility>
#include <vector>

#include "core/gait/gait_analysis.h"
#include "core/gait/stride_edits.h"

namespace metrack::io {

class SessionReader;

struct StoredStrideEdit {
  gait::Leg leg = gait::Leg::kLeft;
  gait::StrideEdit edit;
  std::string author;       // who made it (may be empty)
  std::string created_utc;  // when (ISO-8601), filled in by append_stride_edits when empty
  bool operator==(const StoredStrideEdit&) const = default;
};

std::string stride_edits_path(const std::string& session_path);

// The edits of a session, oldest first; empty without a sidecar. Throws metrack::Error
// naming the file (and the key) for a damaged sidecar or one of another recording.
std::vector<StoredStrideEdit> read_stride_edits(const std::string& session_path,
                                                const std::string& session_created_utc);

// Appends `edits` in order and returns them as stored (created_utc set). Each is checked
// first (gait::check_stride_edit against [start_s, end_s], the session's first and last
// frame times): one bad edit refuses them all with a message naming it, and the sidecar is
// then as it was.
std::vector<StoredStrideEdit> append_stride_edits(const std::string& session_path,
                                                  const std::string& session_created_utc,
                                                  std::vector<StoredStrideEdit> edits,
                                                  double start_s, double end_s);

// Takes the last `count` edits off (all of them when count exceeds their number) and returns
// those taken; a session without edits is left alone.
std::vector<StoredStrideEdit> remove_last_stride_edits(const std::string& session_path,
                                                       const std::string& session_created_utc,
                                                       std::size_t count);

// The edits per leg (index(Leg)) in their order, as gait::GaitInput::edits takes them.
std::array<std::vector<gait::StrideEdit>, 2> stride_edits_by_leg(
    const std::vector<StoredStrideEdit>& edits);

// The session's first and last frame times (s), read without reading every frame.
std::pair<double, double> session_time_span(const SessionReader& reader);

}  // namespace metrack::io
