#pragma once
// A session's reference taken live from an LSL motion-capture stream (record
// --lsl-reference, docs/user/formats/session-format.md#reference-from-lsl). The
// reference distances go where every reference goes, /frames/reference_distance_m, so
// that every reader (older ones too) takes them as the session's reference; the group
// /reference_lsl says where they came from and which clock offsets put them on the
// session's time:
//   /reference_lsl            group, attrs: stream_name, source_id, hostname, uid,
//                             mapping ("RB1=A0,RB2=S0"), session_start_lsl_s (f64: the
//                             LSL clock time of session time 0), samples (i64),
//                             dropped (string, empty: the stream was read to the end)
//   /reference_lsl/offset_time_s  f64 [K]  LSL clock time of each time-correction probe
//   /reference_lsl/offset_s       f64 [K]  local clock - outlet clock at that time
// A mocap sample stamped t by its outlet is at session time t + offset - session_start.
// Written after the recording closed (SWMR forbids new objects while it records).
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace metrack::io {

struct SessionLslReference {
  std::string stream_name, source_id, hostname, uid, mapping, dropped;
  double session_start_lsl_s = 0.0;
  std::int64_t samples = 0;
  std::vector<double> offset_time_s, offset_s;
};

namespace session {
inline constexpr const char* kLslReferenceGroup = "/reference_lsl";
inline constexpr const char* kLslOffsetTime = "/reference_lsl/offset_time_s";
inline constexpr const char* kLslOffset = "/reference_lsl/offset_s";
}  // namespace session

// Replaces the closed session's /frames/reference_distance_m with `reference_m`
// ([pair][frame], NaN = none; one row per frame of the file) and adds /reference_lsl.
// Throws metrack::Error naming the file when it is not a closed session, the shape
// differs, or it already has /reference_lsl.
void store_lsl_reference(const std::string& path, const std::vector<std::vector<double>>& reference_m,
                         const SessionLslReference& info);

// The /reference_lsl group of a session, or nullopt when it has none (a file-imported
// or simulated reference, any older session). Throws naming the file when it is malformed.
std::optional<SessionLslReference> read_lsl_reference(const std::string& path);

}  // namespace metrack::io
