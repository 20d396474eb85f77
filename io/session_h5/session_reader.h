#pragma once
// SessionReader: opens a metrack session file (layout in
// session_format.h and docs/user/formats/session-format.md) for review, replay and evaluation.
//
// Lifecycle: constructor opens the file read-only, checks that it is a
// metrack session, reads the layout, metadata, end reason and the number of
// rows -> read_all() / read_events() / read_raw() any number of times ->
// destructor closes the file.
//
// Files left open by their writer (killed, crashed, out of disk, or still
// recording in another process) carry HDF5's "open for writing" status flag,
// which makes a plain open fail. The reader then opens them in SWMR read
// mode, which ignores the flag and never modifies the file (unlike
// `h5clear -s`), and reports recovered() = true: such a file holds every row
// flushed before the writer stopped. The row counts are those at open time.
//
// Errors are metrack::Error naming the file: "no such file", "not an HDF5
// file", "not a metrack session (format attribute missing)", "unsupported
// session format ...", "truncated or damaged (...)".
//
// The constructor is the session check every command relies on (with
// io/record/session_replay.h's session_rig for the JSON datasets), before
// any loop or allocation sized by the file: each dataset's row count is one
// its allocated chunks can hold (h5::check_rows_stored); sample_rate_hz and
// frame_size lie in core/plausible_range.h's ranges, input_channels and
// coil_count are sane counts; pair_names are unique printable ASCII; the
// estimator attribute is "paper" or "precise"; /frames/time_s is finite and
// strictly increasing, /frames/end_sample strictly increasing, /raw/samples
// no longer than the frames' span; every event time is finite; a distance
// marked valid, or a stored reference, lies in the distance_m range. Every
// refusal names the file, the dataset or attribute, the value and the range.
// (About 25 bytes read per frame and pair: 0.1 s for an hour.)
//
// Thread notes: const after construction; Debian's HDF5 is built thread-safe
// (one global lock), so const methods may be called from any thread.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "io/session_h5/session_types.h"

namespace metrack::io {

class SessionReader {
 public:
  explicit SessionReader(const std::string& path);
  SessionReader(const SessionReader&) = delete;
  SessionReader& operator=(const SessionReader&) = delete;
  SessionReader(SessionReader&&) noexcept;
  SessionReader& operator=(SessionReader&&) noexcept;
  ~SessionReader();

  const std::string& path() const { return path_; }
  const SessionLayout& layout() const { return layout_; }
  const SessionMetadata& metadata() const { return metadata_; }
  const std::string& format() const { return format_; }
  const std::string& created_utc() const { return created_utc_; }
  const std::string& closed_utc() const { return closed_utc_; }  // empty unless closed

  // Rows every per-frame dataset has (the shortest one, for a recovered file
  // whose writer stopped between two datasets' writes).
  std::int64_t frame_count() const { return frame_count_; }
  // Raw sample instants (0 when the session has no raw samples).
  std::int64_t raw_frame_count() const { return raw_frame_count_; }
  std::int64_t event_count() const { return event_count_; }

  // Every per-frame dataset and the events.
  SessionData read_all() const;
  std::vector<SessionEvent> read_events() const;
  // /frames/reference_distance_m alone, [pair][frame] (what a replay needs,
  // without reading every field matrix).
  std::vector<std::vector<double>> read_reference_distances() const;
  // A window of frames [first_frame, first_frame + frames), clamped to the
  // file: time, distances, reasons and reference distances only (what the
  // review's views draw), so that a long session is never read whole.
  SessionWindow read_frames(std::int64_t first_frame, std::int64_t frames) const;
  // The pose datasets of the same window (what an LSL pose stream replays); both
  // empty when the file has none (has_pose() false).
  SessionPoseWindow read_poses(std::int64_t first_frame, std::int64_t frames) const;
  // Every frame's results as the exports and the gait analysis use them: the
  // layout, metadata, events and end state with read_frames() of the whole
  // session (time, distances, reasons, reference distances); the field
  // matrices, coil currents, poses and end samples stay empty (~200 MB less
  // than read_all() for an hour).
  SessionData read_frame_results() const;
  // /frames/pose_rotation of the given pairs only, [pair][frame*9 + 3*row + col]
  // (row-major, NaN = no pose), in the order given; empty vectors when the file
  // has no pose datasets. Throws naming the pair index when out of range.
  std::vector<std::vector<double>> read_pose_rotations(const std::vector<int>& pairs) const;
  // Streaming replay: up to `frames` sample instants from `first_frame` into
  // `interleaved` (frames * input_channels floats). Returns how many were
  // read: fewer at the end of the recording, 0 past it.
  std::int64_t read_raw(std::int64_t first_frame, std::int64_t frames, float* interleaved) const;

  // Why the recording ended; empty when the writer did not close the file.
  const std::string& end_reason() const { return end_reason_; }
  bool closed_cleanly() const { return !recovered_ && !end_reason_.empty(); }
  bool recovered() const { return recovered_; }
  // The file has the pose datasets (metrack 0.2 and later).
  bool has_pose() const { return has_pose_; }
  // The device's latency and lost blocks (group /device, metrack 0.3 on);
  // absent in older files. Latencies are NaN or 0 to 60 s, counts -1 or more.
  const std::optional<SessionDeviceStats>& device_stats() const { return device_stats_; }

 private:
  // The constructor's last step: frame times, frame ends and event times.
  void check_frames_and_events() const;
  // Distances marked valid (reason 0) and stored references (NaN = none)
  // lie in core/plausible_range.h's distance_m range; else throws naming the
  // dataset, frame and pair. Reads the three datasets in blocks.
  void check_distances() const;
  struct File;  // the open HDF5 file; keeps hdf5.h out of this header
  std::string path_;
  std::unique_ptr<File> file_;
  SessionLayout layout_;
  SessionMetadata metadata_;
  std::string format_, created_utc_, closed_utc_, end_reason_;
  std::int64_t frame_count_ = 0, raw_frame_count_ = 0, event_count_ = 0;
  bool recovered_ = false;
  bool has_pose_ = false;
  std::optional<SessionDeviceStats> device_stats_;
};

}  // namespace metrack::io
