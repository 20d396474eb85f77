#pragma once
// What the review workspace holds of an open session: its metadata, events
// and a min/max pyramid per pair of the distances and the reference
// distances (core/review/envelope_pyramid.h), built by reading the distance
// datasets once in windows of frames. Never the raw samples, never the field
// matrices: a 1-hour session (337,500 frames) opens in well under a second
// and its memory does not grow with what is shown (the zoomed views read
// windows through reader().read_frames()).
//
// Lifecycle: construct (opens and reads; throws metrack::Error naming the
// file, e.g. truncated or foreign) -> const queries from any thread (the
// reader is const, HDF5 serializes).
#include <cstdint>
#include <string>
#include <vector>

#include "core/review/envelope_pyramid.h"
#include "core/review/frame_quality.h"
#include "io/session_h5/session_reader.h"

namespace metrack::io {

class SessionOverview {
 public:
  explicit SessionOverview(const std::string& path);

  const SessionReader& reader() const { return reader_; }
  std::int64_t frame_count() const { return reader_.frame_count(); }
  double duration_s() const { return duration_s_; }
  double first_time_s() const { return first_time_s_; }
  double frame_period_s() const { return frame_period_s_; }
  const std::vector<SessionEvent>& events() const { return events_; }
  bool has_reference() const { return has_reference_; }
  // The whole session's data quality (valid %, dropped frames, coil alarms),
  // counted as the clinician report counts it.
  const review::FrameQualityCounter& quality() const { return quality_; }

  // The frame at or after time t (clamped to the session).
  std::int64_t frame_at(double time_s) const;

  // Per pair: min/max of the distance (and reference) over `columns` columns
  // of frames [first, first + count); an empty envelope means "read the
  // frames" (fewer than a block per column).
  review::EnvelopePyramid::Envelope distance_envelope(std::size_t pair, std::int64_t first,
                                                      std::int64_t count,
                                                      std::size_t columns) const;
  review::EnvelopePyramid::Envelope reference_envelope(std::size_t pair, std::int64_t first,
                                                       std::int64_t count,
                                                       std::size_t columns) const;

 private:
  SessionReader reader_;
  std::vector<review::EnvelopePyramid> distance_, reference_;
  std::vector<SessionEvent> events_;
  review::FrameQualityCounter quality_{0};
  double duration_s_ = 0.0, first_time_s_ = 0.0, frame_period_s_ = 0.0;
  bool has_reference_ = false;
};

}  // namespace metrack::io
