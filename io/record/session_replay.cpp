#include "io/record/session_replay.h"

#include <cmath>

#include "core/error.h"
#include "core/frame_time.h"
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
  Rig rig = parse_rig(reader.layout().rig_json, reader.path() + ":/rig_json");
  // The pair names are stored twice (the root attribute and the rig): a
  // difference means damage, and every per-pair column would be misnamed.
  if (pair_names(rig) != reader.layout().pair_names)
    throw Error(reader.path() + ": truncated or damaged (its pair_names do not match its rig)");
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
