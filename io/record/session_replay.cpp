#include "io/record/session_replay.h"

#include <cmath>

#include "core/error.h"
#include "core/frame_time.h"
#include "io/calibration_json.h"
#include "io/distances_tsv.h"
#include "io/rig_json.h"

namespace metrack::io {

void require_raw_samples(const SessionReader& reader, const std::string& purpose) {
  if (!reader.layout().raw || reader.raw_frame_count() == 0)
    throw Error(reader.path() +
                ": the session holds no raw samples (recorded with --no-raw?): nothing to " +
                purpose);
}

Rig session_rig(const SessionReader& reader) {
  const std::string& path = reader.path();
  const SessionLayout& layout = reader.layout();
  Rig rig;
  try {
    rig = parse_rig(layout.rig_json, path + ":/rig_json");
  } catch (const Error& e) {
    // Whatever the rig reader says, the message names the session.
    const std::string what = e.what();
    throw Error(what.rfind(path, 0) == 0 ? what : path + ":/rig_json: " + what);
  }
  // The root attributes repeat the rig's values and size the datasets: a
  // difference means damage, and every per-pair column would be misnamed or
  // every time misscaled.
  const auto differs = [&](const std::string& attribute, const std::string& stored,
                           const std::string& in_rig) {
    throw Error(path + ": truncated or damaged (the root attribute " + attribute + " is " + stored +
                ", its /rig_json says " + in_rig + ")");
  };
  const auto names = pair_names(rig);
  if (names != layout.pair_names) {
    const auto list = [](const std::vector<std::string>& v) {
      std::string out;
      for (const auto& n : v) out += (out.empty() ? "" : ",") + n;
      return out;
    };
    differs("pair_names", list(layout.pair_names), list(names));
  }
  if (rig.sample_rate_hz != layout.sample_rate_hz)
    differs("sample_rate_hz", std::to_string(layout.sample_rate_hz) + " Hz",
            std::to_string(rig.sample_rate_hz) + " Hz");
  if (rig.frame_size != layout.frame_size)
    differs("frame_size", std::to_string(layout.frame_size), std::to_string(rig.frame_size));
  if (rig.coil_count() != layout.coils)
    differs("coil_count", std::to_string(layout.coils), std::to_string(rig.coil_count()));
  if (layout.raw && rig.required_input_channels() > layout.input_channels)
    differs("input_channels", std::to_string(layout.input_channels),
            "the rig reads " + std::to_string(rig.required_input_channels()));
  // The calibration applied while recording: a broken one is damage, not
  // "uncalibrated" (its distances were corrected with it).
  if (!layout.calibration_json.empty()) {
    try {
      (void)parse_calibration(layout.calibration_json, path + ":/calibration_json");
    } catch (const Error& e) {
      const std::string what = e.what();
      throw Error(what.rfind(path, 0) == 0 ? what : path + ":/calibration_json: " + what);
    }
  }
  return rig;
}

namespace {
std::shared_ptr<SessionReader> open_with_raw(const std::string& path) {
  auto reader = std::make_shared<SessionReader>(path);
  require_raw_samples(*reader, "replay");
  return reader;
}
}  // namespace

SessionReplayDevice::SessionReplayDevice(const std::string& path, ReplayOptions options)
    : SessionReplayDevice(open_with_raw(path), options) {}

SessionReplayDevice::SessionReplayDevice(std::shared_ptr<SessionReader> reader,
                                         ReplayOptions options)
    : ReplayDevice(
          "replay:" + reader->path(), reader->layout().input_channels,
          reader->layout().sample_rate_hz, reader->raw_frame_count(),
          [reader, next = std::int64_t{options.first_sample}](float* b, SampleIndex n) mutable {
            const std::int64_t got = reader->read_raw(next, n, b);
            next += got;
            return static_cast<SampleIndex>(got);
          },
          options),
      reader_(std::move(reader)) {
  rig_ = session_rig(*reader_);
  if (options.first_sample < 0 || options.first_sample >= reader_->raw_frame_count())
    throw Error(reader_->path() + ": cannot start the replay at " +
                std::to_string(static_cast<double>(options.first_sample) /
                               reader_->layout().sample_rate_hz) +
                " s: the session is " +
                std::to_string(static_cast<double>(reader_->raw_frame_count()) /
                               reader_->layout().sample_rate_hz) +
                " s long");
  reference_m_ = reader_->read_reference_distances();
  for (const auto& pair : reference_m_)
    for (double r : pair) has_reference_ |= std::isfinite(r);
}

bool SessionReplayDevice::reference_distances_m(double t_s, std::vector<double>& out) const {
  if (!has_reference_) return false;
  // The replayed frame at t is the recorded one at the same index.
  const std::int64_t i = frame_at_time(t_s, rig_);
  out.resize(reference_m_.size());
  for (std::size_t p = 0; p < reference_m_.size(); ++p)
    out[p] = i >= 0 && i < static_cast<std::int64_t>(reference_m_[p].size()) ? reference_m_[p][i]
                                                                             : std::nan("");
  return true;
}

}  // namespace metrack::io
