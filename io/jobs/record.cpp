#include "io/jobs/record.h"

#include <chrono>
#include <cmath>
#include <filesystem>

#include "core/error.h"
#include "core/estimator/field_smoother.h"
#include "io/acquisition/acquisition.h"
#include "io/output_file.h"

namespace metrack::io {

RecordReport run_record(const RecordOptions& o, const RecordStatus& status) {
  if (o.out_path.empty()) throw Error("record: --out is required");
  if (!(o.duration_s >= 0.0) || !std::isfinite(o.duration_s))
    throw Error("--duration must be a non-negative number of seconds");
  // A bad --out is refused before a device is opened.
  check_output_path(
      o.out_path,
      {o.source.replay_path, o.source.rig_path, o.source.reference_path, o.calibration_path}, false,
      FileKind::kSession, "--out");
  Acquisition acquisition;
  acquisition.open(o.source, o.calibration_path);
  if (!o.estimator.empty()) acquisition.set_estimator(estimator::parse_estimator(o.estimator));
  RecordReport r;
  r.warnings = acquisition.calibration().warnings;
  if (!acquisition.calibration().rig_mismatch.empty())
    r.warnings.push_back(acquisition.calibration().rig_mismatch);
  RecordingRequest request;
  request.path = o.out_path;
  request.metadata = o.metadata;
  request.raw = o.raw;
  request.duration_s = o.duration_s;
  request.flush_interval_s = o.flush_interval_s;
  request.min_free_bytes = o.min_free_bytes;
  acquisition.start_recording(request);

  const Rig& rig = acquisition.source().rig;
  const auto seconds = [&](std::int64_t frames) {
    return static_cast<double>(frames) * rig.frame_size / rig.sample_rate_hz;
  };
  Engine& engine = *acquisition.engine();
  auto last = std::chrono::steady_clock::now();
  while (!engine.wait_stopped(std::chrono::milliseconds(100))) {
    const auto now = std::chrono::steady_clock::now();
    if (status && now - last >= std::chrono::milliseconds(500)) {
      last = now;
      const EngineStats st = engine.stats();
      if (!status(st, seconds(st.frames_in))) break;  // Ctrl-C
    }
  }
  acquisition.stop();  // closes the session in every case
  const RecordingSummary& s = *acquisition.last_recording();
  r.path = s.path;
  r.stats = engine.stats();
  r.failed = s.failed;
  r.end_reason = s.end_reason;
  r.closed_cleanly = s.closed_cleanly;
  r.created = s.created;
  if (!r.created) {
    std::error_code ec;
    r.error = std::filesystem::exists(std::filesystem::symlink_status(o.out_path, ec))
                  ? o.out_path +
                        ": exists: another program created it after metrack checked the name; "
                        "this recording wrote nothing to it (metrack never overwrites a "
                        "recording: choose another name)"
                  : o.out_path + ": this recording wrote nothing: " + s.close_error;
  }
  r.frames = s.frames;
  r.duration_s = s.duration_s;
  r.bytes = s.bytes;
  if (status) status(r.stats, r.duration_s);
  return r;
}

}  // namespace metrack::io
