#include "io/record/session_record.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>

#include "core/error.h"
#include "io/distances_tsv.h"
#include "io/output_file.h"
#include "io/rig_json.h"
#include "io/session_h5/session_reader.h"

namespace metrack::io {

SessionLayout session_layout(const Rig& rig, int input_channels, bool raw) {
  SessionLayout l;
  l.sample_rate_hz = rig.sample_rate_hz;
  l.frame_size = rig.frame_size;
  l.input_channels = input_channels;
  l.coils = rig.coil_count();
  l.pair_names = pair_names(rig);
  l.raw = raw;
  l.rig_json = rig_to_json(rig).dump(2);
  return l;
}

int stored_input_channels(const Rig& rig, int device_channels, bool all_channels) {
  if (all_channels) return device_channels;
  return std::min(device_channels, rig.required_input_channels());
}

double raw_data_rate_mb_per_s(const Rig& rig, int stored_channels) {
  return rig.sample_rate_hz * static_cast<double>(stored_channels) * sizeof(float) / 1e6;
}

SessionRecordTarget::SessionRecordTarget(const std::string& path, const Rig& rig,
                                         int input_channels_hint, SessionRecordOptions options)
    : path_(path),
      rig_(rig),
      channels_hint_(input_channels_hint),
      options_(std::move(options)),
      raw_(options_.raw) {
  // A session is written in place and never replaces a file (output_file.h).
  check_output_path(path, {}, /*force=*/false, FileKind::kSession, "session");
  pairs_ = rig.pair_count();
  distance_m_.resize(pairs_);
  field_.resize(9 * static_cast<std::size_t>(pairs_));
  residual_rad_.resize(pairs_);
  reference_m_.resize(pairs_);
  pose_position_m_.resize(3 * static_cast<std::size_t>(pairs_));
  pose_rotation_.resize(9 * static_cast<std::size_t>(pairs_));
  reason_.resize(pairs_);
}

SessionRecordTarget::~SessionRecordTarget() = default;  // the writer closes itself

void SessionRecordTarget::create(int input_channels) {
  // One attempt only: a file that appeared under this name is someone
  // else's, and a second attempt must not find it "closed" by us.
  if (!create_error_.empty()) throw Error(create_error_);
  try {
    create_writer(input_channels);
  } catch (const std::exception& e) {
    if (!writer_) create_error_ = e.what();
    throw;
  }
}

void SessionRecordTarget::create_writer(int input_channels) {
  stored_channels_ = stored_input_channels(rig_, input_channels, options_.all_channels);
  SessionLayout layout = session_layout(rig_, stored_channels_, raw_);
  layout.device_input_channels = input_channels;
  layout.calibration_json = options_.calibration_json;
  layout.estimator = options_.estimator;
  layout.stimulus = options_.stimulus;
  writer_ = std::make_unique<SessionWriter>(path_, layout, options_.metadata, options_.writer);
  for (const auto& [t, label] : pending_events_) writer_->add_event(t, label);
  pending_events_.clear();
}

void SessionRecordTarget::write(const float* raw, int frames, int channels,
                                const FrameResult& result, const std::vector<double>& reference_m) {
  if (!writer_) create(channels);  // the writer checks later shapes against its layout
  if (raw_ && stored_channels_ == channels) {
    writer_->append_raw(raw, frames);
  } else if (raw_) {
    // The first stored_channels_ columns of every row (sized once; the frame
    // size is fixed for the session).
    const auto k = static_cast<std::size_t>(stored_channels_);
    stored_frame_.resize(static_cast<std::size_t>(frames) * k);
    for (int f = 0; f < frames; ++f)
      std::copy_n(raw + static_cast<std::size_t>(f) * static_cast<std::size_t>(channels), k,
                  stored_frame_.data() + static_cast<std::size_t>(f) * k);
    writer_->append_raw(stored_frame_.data(), frames);
  }
  if (static_cast<int>(result.pairs.size()) != pairs_)
    throw Error("session " + path_ + ": a frame with " + std::to_string(result.pairs.size()) +
                " pairs, the rig has " + std::to_string(pairs_));
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  for (int p = 0; p < pairs_; ++p) {
    const PairResult& r = result.pairs[p];
    const bool valid = result.window_full && r.valid;
    distance_m_[p] = valid ? r.distance_m : nan;
    reason_[p] = static_cast<std::uint8_t>(
        valid ? InvalidReason::kNone
              : (result.window_full ? r.reason : InvalidReason::kWindowFilling));
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        field_[9 * static_cast<std::size_t>(p) + 3 * i + j] =
            result.window_full ? r.field.theta(i, j) : nan;
    residual_rad_[p] = result.window_full ? r.field.phase_residual_rms_rad : nan;
    reference_m_[p] = p < static_cast<int>(reference_m.size()) ? reference_m[p] : nan;
    const bool pose = valid && r.pose_valid;
    const Eigen::Vector3d position =
        pose ? hemisphere_position(r.pose) : Eigen::Vector3d::Constant(nan);
    for (int k = 0; k < 3; ++k) pose_position_m_[3 * static_cast<std::size_t>(p) + k] = position(k);
    // The sensor's axes in the actuator frame: the transpose of the paper's R.
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        pose_rotation_[9 * static_cast<std::size_t>(p) + 3 * i + j] =
            pose ? r.pose.rotation(j, i) : nan;
  }
  FrameRecord row;
  row.end_sample = result.end;
  row.time_s = result.time_s;
  row.distance_m = distance_m_;
  row.reason = reason_;
  row.field_matrix = field_;
  row.phase_residual_rad = residual_rad_;
  row.coil_current_a = result.coil_current_a;
  row.reference_distance_m = reference_m_;
  row.pose_position_m = pose_position_m_;
  row.pose_rotation = pose_rotation_;
  writer_->append_frame(row);
}

void SessionRecordTarget::add_event(double time_s, const std::string& label) {
  if (writer_)
    writer_->add_event(time_s, label);
  else
    pending_events_.emplace_back(time_s, label);
}

bool SessionRecordTarget::poll(std::string& why_not) {
  if (!writer_ || writer_->maybe_flush()) return true;
  why_not = writer_->end_reason().empty() ? "the session file was closed" : writer_->end_reason();
  return false;
}

void SessionRecordTarget::device_health(const DeviceHealth& h, std::int64_t dropped_frames) {
  SessionDeviceStats d;
  if (h.input_latency_s) d.input_latency_s = *h.input_latency_s;
  if (h.output_latency_s) d.output_latency_s = *h.output_latency_s;
  if (h.loopback_offset_samples) d.loopback_offset_samples = *h.loopback_offset_samples;
  d.input_overflows = static_cast<std::int64_t>(h.input_overflows);
  d.output_underflows = static_cast<std::int64_t>(h.output_underflows);
  d.dropped_frames = dropped_frames;
  device_stats_ = d;
}

void SessionRecordTarget::close(const std::string& end_reason) {
  if (!writer_) {
    try {
      create(std::max(channels_hint_, 1));
    } catch (const std::exception&) {
      closed_ok_ = false;  // nothing written; create_error() says why
      return;
    }
  }
  if (device_stats_) writer_->set_device_stats(*device_stats_);
  writer_->close(end_reason.empty() ? "stopped" : end_reason);
  end_reason_ = writer_->end_reason();
  // The summary says what the file holds, not what was handed to the writer.
  try {
    const SessionReader back(path_);
    frames_in_file_ = back.frame_count();
    closed_ok_ = back.closed_cleanly();
    if (!back.end_reason().empty()) end_reason_ = back.end_reason();
  } catch (const std::exception& e) {
    closed_ok_ = false;
    frames_in_file_ = 0;
    read_back_error_ = e.what();
  }
}

}  // namespace metrack::io
