#include "io/session_h5/session_writer.h"

#include <fcntl.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <iterator>
#include <limits>
#include <system_error>
#include <vector>

#include "core/error.h"
#include "core/pipeline.h"
#include "io/session_h5/h5_util.h"
#include "io/session_h5/session_format.h"
#include "io/session_h5/session_time.h"
#include "io/version.h"

namespace metrack::io {

using h5::Column;
using h5::Handle;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Fixed-length root attributes rewritten at close. Fixed-length because a
// variable-length string would go to the global heap, which SWMR writing
// does not cover; attributes themselves must exist before SWMR starts.
constexpr std::size_t kEndReasonBytes = 512;
constexpr std::size_t kUtcBytes = 40;
std::string format_bytes(std::uint64_t bytes) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.2f MB", static_cast<double>(bytes) / 1e6);
  return buf;
}

// A write error as a user reads it. HDF5's file driver describes a failed
// write with its internals ("file write failed: time = ..., buf = 0x...,
// bytes actually written = 18446744073709551615, ..."); what matters is the
// system's reason, which it quotes as "error message = '...'". So
// "s.h5: flushing /raw/samples (HDF5: ... error message = 'No space left on
// device' ...)" becomes "s.h5: flushing /raw/samples: disk full (No space left
// on device)". Messages without that part are left as they are.
std::string plain_write_error(const std::string& message) {
  const std::size_t hdf5 = message.find(" (HDF5: ");
  const std::string key = "error message = '";
  const std::size_t at = message.find(key, hdf5 == std::string::npos ? 0 : hdf5);
  if (hdf5 == std::string::npos || at == std::string::npos) return message;
  const std::size_t from = at + key.size();
  const std::size_t to = message.find('\'', from);
  const std::string reason = message.substr(from, to == std::string::npos ? to : to - from);
  const bool full = message.find("errno = " + std::to_string(ENOSPC) + ",") != std::string::npos ||
                    reason == std::strerror(ENOSPC);
  return message.substr(0, hdf5) + ": " + (full ? "disk full (" + reason + ")" : reason);
}

void validate(const std::string& path, const SessionLayout& layout) {
  const auto bad = [&](const std::string& what) {
    throw Error(path + ": cannot record a session: " + what);
  };
  if (!(layout.sample_rate_hz > 0.0) || !std::isfinite(layout.sample_rate_hz)) {
    bad("sample_rate_hz must be positive");
  }
  if (layout.frame_size <= 0) bad("frame_size must be positive");
  if (layout.pair_names.empty()) bad("no pairs");
  if (layout.coils <= 0) bad("no coils");
  if (layout.raw && layout.input_channels <= 0) bad("raw samples need input_channels > 0");
  if (layout.input_channels < 0) bad("input_channels is negative");
}

std::string reason_codes() {
  // Self-describing file: the InvalidReason names, as the pipeline spells them.
  std::string codes;
  for (int code = 0; code < 256; ++code) {
    const std::string name = to_string(static_cast<InvalidReason>(code));
    if (name == "?") break;
    if (!codes.empty()) codes += "; ";
    codes += std::to_string(code) + " = " + name;
  }
  return codes;
}

}  // namespace

struct SessionWriter::State {
  std::string path;
  SessionLayout layout;
  Options options;

  Handle file;
  Handle string_label_type;  // fixed-length event labels (memory = file type)
  Handle end_reason_type;
  Handle utc_type;
  int fd = -1;  // for fsync; owned by HDF5's sec2 driver

  // Frame columns, in FORMAT order.
  Column end_sample, time_s, distance, reason, field, phase, current, reference, pose_position,
      pose_rotation;
  Column raw;
  Column event_time, event_label;

  std::int64_t frames = 0, raw_frames = 0, events = 0;
  std::int64_t frames_flushed = 0, raw_frames_flushed = 0;
  std::chrono::steady_clock::time_point last_flush;
  std::vector<double> nan_row;  // NaNs for rows a frame does not give (reference, pose)
  std::vector<char> label_buf;  // one fixed-length label

  SessionDeviceStats device;  // written into /device at close

  bool closed = false;
  bool close_ok = false;
  std::string failure;  // first write error; the writer then only closes
  std::string end_reason;
  std::string close_error;

  Column* frame_columns[10] = {&end_sample,    &time_s, &distance, &reason,  &pose_position,
                               &pose_rotation, &field,  &phase,    &current, &reference};
  std::vector<Column*> all_columns() {
    std::vector<Column*> all(std::begin(frame_columns), std::end(frame_columns));
    all.insert(all.end(), {&raw, &event_time, &event_label});
    return all;
  }

  void require_writable() const {
    if (closed) throw Error(path + ": session already closed (" + end_reason + ")");
    if (!failure.empty()) throw Error(path + ": session stopped after a write error: " + failure);
  }

  // Runs a write step; the first error marks the writer failed.
  template <typename F>
  void guarded(F&& step) {
    try {
      step();
    } catch (const std::exception& e) {
      const std::string plain = plain_write_error(e.what());
      if (failure.empty()) failure = plain;
      throw Error(plain);
    }
  }

  std::size_t staged_bytes() const {
    std::size_t n = raw.staged_bytes() + event_time.staged_bytes() + event_label.staged_bytes();
    for (const Column* c : frame_columns) n += c->staged_bytes();
    return n;
  }

  // raw_tail: what a flush writes of the raw samples' last, partial chunk
  // (see Column::Tail). Holding it back adds at most one raw chunk (0.1 s)
  // to what a crash can lose; the per-frame columns are small and always
  // flushed whole, partial chunk included.
  void flush_now(Column::Tail raw_tail) {
    for (Column* c : frame_columns) c->write_staged(path);
    if (layout.raw) raw.write_staged(path, raw_tail);
    event_time.write_staged(path);
    event_label.write_staged(path);
    for (Column* c : frame_columns) c->flush(path);
    if (layout.raw) raw.flush(path);
    event_time.flush(path);
    event_label.flush(path);
    h5::check_status(H5Fflush(file.get(), H5F_SCOPE_LOCAL), path, "flushing the file");
    if (options.fsync && fd >= 0 && ::fsync(fd) != 0) {
      throw Error(path + ": fsync failed: " + std::strerror(errno));
    }
    for (Column* c : all_columns()) c->mark_durable();
    frames_flushed = frames;
    raw_frames_flushed = static_cast<std::int64_t>(raw.rows_on_disk());
    last_flush = std::chrono::steady_clock::now();
    // HDF5 keeps freed metadata blocks on its own free lists, one per block
    // size; a growing chunk index needs ever larger blocks, so without this
    // the recorder's RSS grew ~3 MB per hour of audio (packaging/soak-record.sh).
    H5garbage_collect();
  }

  // Faster than real time (record --fast, replay), the chunks of one flush
  // interval would overflow the chunk cache: flush by data as well as by time.
  void flush_if_cache_full() {
    bool due = raw.flush_due() || event_time.flush_due() || event_label.flush_due();
    for (const Column* c : frame_columns) due = due || c->flush_due();
    if (due) flush_now(Column::Tail::kWholeChunksIfCompressed);
  }

  void write_fixed_root_attr(const char* name, hid_t type, std::size_t bytes,
                             const std::string& value) {
    h5::rewrite_fixed_string_attr(file.get(), name, type, bytes, value, path);
  }

  void create_fixed_root_attr(const char* name, hid_t type, std::size_t bytes) {
    h5::create_fixed_string_attr(file.get(), name, type, bytes, path);
  }

  // /device's attributes: created (at creation) or given new values (at
  // close; same types and sizes, so allowed while SWMR writing).
  void write_device_attrs(hid_t group, const SessionDeviceStats& d, bool create) {
    const auto put = [&](const char* name, hid_t file_type, hid_t mem_type, const void* value) {
      if (create) {
        if (file_type == H5T_IEEE_F64LE)
          h5::write_attr(group, name, *static_cast<const double*>(value), path);
        else
          h5::write_attr(group, name, *static_cast<const std::int64_t*>(value), path);
        return;
      }
      const Handle a = h5::own_attr(H5Aopen(group, name, H5P_DEFAULT), path,
                                    std::string("opening /device attribute ") + name);
      h5::check_status(H5Awrite(a.get(), mem_type, value), path,
                       std::string("writing /device attribute ") + name);
    };
    put(session::kDevInputLatency, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &d.input_latency_s);
    put(session::kDevOutputLatency, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &d.output_latency_s);
    put(session::kDevLoopbackOffset, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &d.loopback_offset_samples);
    put(session::kDevInputOverflows, H5T_STD_I64LE, H5T_NATIVE_INT64, &d.input_overflows);
    put(session::kDevOutputUnderflows, H5T_STD_I64LE, H5T_NATIVE_INT64, &d.output_underflows);
    put(session::kDevDroppedFrames, H5T_STD_I64LE, H5T_NATIVE_INT64, &d.dropped_frames);
  }

  void create_contents(const SessionMetadata& metadata_in) {
    const std::string& p = path;
    SessionMetadata metadata = metadata_in;
    const std::string now = session::utc_now_iso8601();
    if (metadata.start_time_utc.empty()) metadata.start_time_utc = now;
    if (metadata.software_version.empty())
      metadata.software_version = metrack::io::version_string();

    const hid_t root = file.get();
    h5::write_attr(root, session::kAttrFormat, std::string(session::kFormat), p);
    h5::write_attr(root, session::kAttrSoftwareVersion, metadata.software_version, p);
    h5::write_attr(root, session::kAttrCreatedUtc, now, p);
    h5::write_attr(root, session::kAttrSampleRate, layout.sample_rate_hz, p);
    h5::write_attr(root, session::kAttrFrameSize, std::int64_t{layout.frame_size}, p);
    h5::write_attr(root, session::kAttrInputChannels, std::int64_t{layout.input_channels}, p);
    h5::write_attr(root, session::kAttrCoilCount, std::int64_t{layout.coils}, p);
    h5::write_attr(root, session::kAttrPairNames, layout.pair_names, p);
    h5::write_attr(root, session::kAttrEstimator, layout.estimator, p);
    h5::write_attr(root, session::kAttrDeviceInputChannels,
                   std::int64_t{std::max(layout.device_input_channels, layout.input_channels)}, p);
    end_reason_type = h5::fixed_string_type(kEndReasonBytes, p);
    utc_type = h5::fixed_string_type(kUtcBytes, p);
    create_fixed_root_attr(session::kAttrEndReason, end_reason_type.get(), kEndReasonBytes);
    create_fixed_root_attr(session::kAttrClosedUtc, utc_type.get(), kUtcBytes);

    h5::write_string_dataset(root, session::kRigJson, layout.rig_json, p);
    if (!layout.calibration_json.empty())
      h5::write_string_dataset(root, session::kCalibrationJson, layout.calibration_json, p);
    {
      const Handle meta = h5::own_group(
          H5Gcreate2(root, session::kMetadataGroup, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), p,
          "creating /metadata");
      h5::write_attr(meta.get(), session::kMetaSubject, metadata.subject, p);
      h5::write_attr(meta.get(), session::kMetaTask, metadata.task, p);
      h5::write_attr(meta.get(), session::kMetaOperator, metadata.operator_name, p);
      h5::write_attr(meta.get(), session::kMetaNotes, metadata.notes, p);
      h5::write_attr(meta.get(), session::kMetaStartTime, metadata.start_time_utc, p);
      h5::write_attr(meta.get(), session::kMetaSoftwareVersion, metadata.software_version, p);
      h5::write_attr(meta.get(), session::kMetaSource, metadata.source, p);
    }
    {
      // Created with "not known" values: SWMR allows no new attributes later,
      // only new values of fixed-size ones (close()).
      const Handle dev = h5::own_group(
          H5Gcreate2(root, session::kDeviceGroup, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), p,
          "creating /device");
      const SessionDeviceStats unknown;
      write_device_attrs(dev.get(), unknown, /*create=*/true);
    }
    if (layout.stimulus) {
      const Handle st = h5::own_group(
          H5Gcreate2(root, session::kStimulusGroup, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), p,
          "creating /stimulus");
      h5::write_attr(st.get(), session::kStimCoilsDriven,
                     std::int64_t{layout.stimulus->coils_driven ? 1 : 0}, p);
      h5::write_attr(st.get(), session::kStimHelmholtzChannel,
                     std::int64_t{layout.stimulus->helmholtz_output_channel}, p);
      h5::write_attr(st.get(), session::kStimHelmholtzRms, layout.stimulus->helmholtz_noise_rms_v,
                     p);
    }
    for (const char* g : {session::kFramesGroup, session::kEventsGroup}) {
      h5::own_group(H5Gcreate2(root, g, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), p,
                    std::string("creating ") + g);
    }

    const hsize_t P = static_cast<hsize_t>(layout.pairs());
    const hsize_t C = static_cast<hsize_t>(layout.coils);
    const hsize_t chunk = session::kFrameChunk;
    const int level = session::kFrameDeflateLevel;
    const std::int64_t no_sample = -1;
    const std::uint8_t no_reason = 255;
    const auto d = sizeof(double);
    end_sample = Column(root, session::kEndSample, H5T_STD_I64LE, H5T_NATIVE_INT64,
                        sizeof(std::int64_t), {}, chunk, level, &no_sample, p);
    time_s = Column(root, session::kTime, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, d, {}, chunk, level,
                    &kNaN, p);
    distance = Column(root, session::kDistance, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, d * P, {P},
                      chunk, level, &kNaN, p);
    reason = Column(root, session::kReason, H5T_STD_U8LE, H5T_NATIVE_UINT8, P, {P}, chunk, level,
                    &no_reason, p);
    field = Column(root, session::kFieldMatrix, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, d * P * 9,
                   {P, 3, 3}, chunk, level, &kNaN, p);
    phase = Column(root, session::kPhaseResidual, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, d * P, {P},
                   chunk, level, &kNaN, p);
    current = Column(root, session::kCoilCurrent, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, d * C * 2,
                     {C, 2}, chunk, level, &kNaN, p);
    reference = Column(root, session::kReferenceDistance, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, d * P,
                       {P}, chunk, level, &kNaN, p);
    pose_position = Column(root, session::kPosePosition, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE,
                           d * P * 3, {P, 3}, chunk, level, &kNaN, p);
    pose_rotation = Column(root, session::kPoseRotation, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE,
                           d * P * 9, {P, 3, 3}, chunk, level, &kNaN, p);
    {
      const Handle ds = h5::own_dataset(H5Dopen2(root, session::kReason, H5P_DEFAULT), p,
                                        "opening /frames/reason");
      h5::write_attr(ds.get(), session::kAttrReasonCodes, reason_codes(), p);
    }

    if (layout.raw) {
      h5::own_group(H5Gcreate2(root, session::kRawGroup, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), p,
                    "creating /raw");
      const hsize_t K = static_cast<hsize_t>(layout.input_channels);
      const auto raw_chunk = static_cast<hsize_t>(
          std::max(1.0, std::round(session::kRawChunkSeconds * layout.sample_rate_hz)));
      raw = Column(root, session::kRawSamples, H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, sizeof(float) * K,
                   {K}, raw_chunk, session::kRawDeflateLevel, nullptr, p);
    }

    string_label_type = h5::fixed_string_type(session::kEventLabelBytes, p);
    event_time = Column(root, session::kEventTime, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, d, {},
                        session::kEventChunk, level, &kNaN, p);
    event_label =
        Column(root, session::kEventLabel, string_label_type.get(), string_label_type.get(),
               session::kEventLabelBytes, {}, session::kEventChunk, level, nullptr, p);

    nan_row.assign(9 * P, kNaN);  // the widest per-pair row (a rotation per pair)
    label_buf.assign(session::kEventLabelBytes, '\0');
  }

  // Closes every dataset, then the file; false if any close failed.
  bool close_handles() {
    bool ok = true;
    for (Column* c : frame_columns) ok = c->close() >= 0 && ok;
    ok = raw.close() >= 0 && ok;
    ok = event_time.close() >= 0 && ok;
    ok = event_label.close() >= 0 && ok;
    ok = string_label_type.close() >= 0 && ok;
    ok = end_reason_type.close() >= 0 && ok;
    ok = utc_type.close() >= 0 && ok;
    ok = file.close() >= 0 && ok;
    fd = -1;
    return ok;
  }
};

SessionWriter::SessionWriter(const std::string& path, const SessionLayout& layout,
                             const SessionMetadata& metadata)
    : SessionWriter(path, layout, metadata, Options{}) {}

SessionWriter::SessionWriter(const std::string& path, const SessionLayout& layout,
                             const SessionMetadata& metadata, Options options)
    : s_(std::make_unique<State>()) {
  validate(path, layout);
  s_->path = path;
  s_->layout = layout;
  s_->options = options;

  const h5::QuietErrors quiet;
  s_->file = h5::create_new_file(path, "a session file", "the session file");

  s_->fd = h5::start_swmr_writing(
      s_->file.get(), path, [&] { s_->create_contents(metadata); },
      [&] {
        for (Column* c : s_->all_columns()) c->reopen(s_->file.get(), path);
      },
      [&] { s_->close_handles(); });
  s_->last_flush = std::chrono::steady_clock::now();
}

SessionWriter::~SessionWriter() {
  if (s_ && !s_->closed) close("aborted: writer destroyed without close()");
}

void SessionWriter::append_raw(const float* interleaved, std::int64_t frames) {
  State& s = *s_;
  s.require_writable();
  if (!s.layout.raw) throw Error(s.path + ": raw samples are not recorded in this session");
  if (frames <= 0) return;
  const h5::QuietErrors quiet;
  s.guarded([&] {
    s.raw.stage(interleaved, static_cast<std::size_t>(frames));
    // Whole chunks only: each raw chunk is then compressed and written once.
    if (s.raw.chunk_ready()) s.raw.write_staged(s.path, Column::Tail::kWholeChunks);
    s.flush_if_cache_full();
  });
  s.raw_frames += frames;
}

void SessionWriter::append_frame(const FrameRecord& f) {
  State& s = *s_;
  s.require_writable();
  const std::size_t P = s.layout.pair_names.size();
  const auto C = static_cast<std::size_t>(s.layout.coils);
  const auto check_size = [&](const char* field, std::size_t got, std::size_t want) {
    if (got != want) {
      throw Error(s.path + ": frame " + std::to_string(s.frames) + ": " + field + " has " +
                  std::to_string(got) + " values, the layout needs " + std::to_string(want));
    }
  };
  check_size("distance_m", f.distance_m.size(), P);
  check_size("reason", f.reason.size(), P);
  check_size("field_matrix", f.field_matrix.size(), 9 * P);
  check_size("phase_residual_rad", f.phase_residual_rad.size(), P);
  check_size("coil_current_a", f.coil_current_a.size(), C);
  if (!f.reference_distance_m.empty()) {
    check_size("reference_distance_m", f.reference_distance_m.size(), P);
  }
  if (!f.pose_position_m.empty()) check_size("pose_position_m", f.pose_position_m.size(), 3 * P);
  if (!f.pose_rotation.empty()) check_size("pose_rotation", f.pose_rotation.size(), 9 * P);

  const h5::QuietErrors quiet;
  s.guarded([&] {
    s.end_sample.stage(&f.end_sample, 1);
    s.time_s.stage(&f.time_s, 1);
    s.distance.stage(f.distance_m.data(), 1);
    s.reason.stage(f.reason.data(), 1);
    s.field.stage(f.field_matrix.data(), 1);
    s.phase.stage(f.phase_residual_rad.data(), 1);
    // std::complex<double> is layout-compatible with double[2] ([complex.numbers]).
    s.current.stage(f.coil_current_a.data(), 1);
    s.reference.stage(
        f.reference_distance_m.empty() ? s.nan_row.data() : f.reference_distance_m.data(), 1);
    s.pose_position.stage(f.pose_position_m.empty() ? s.nan_row.data() : f.pose_position_m.data(),
                          1);
    s.pose_rotation.stage(f.pose_rotation.empty() ? s.nan_row.data() : f.pose_rotation.data(), 1);
    if (s.time_s.chunk_ready()) {
      for (Column* c : s.frame_columns) c->write_staged(s.path);
      s.flush_if_cache_full();
    }
  });
  ++s.frames;
}

void SessionWriter::add_event(double time_s, const std::string& label) {
  State& s = *s_;
  s.require_writable();
  const h5::QuietErrors quiet;
  const std::string cut = h5::utf8_prefix(label, session::kEventLabelBytes - 1);
  std::fill(s.label_buf.begin(), s.label_buf.end(), '\0');
  std::copy(cut.begin(), cut.end(), s.label_buf.begin());
  s.guarded([&] {
    s.event_time.stage(&time_s, 1);
    s.event_label.stage(s.label_buf.data(), 1);
  });
  ++s.events;
}

bool SessionWriter::maybe_flush() {
  State& s = *s_;
  if (s.closed) return false;
  s.require_writable();
  if (s.options.min_free_bytes > 0) {
    struct statvfs fs {};
    if (::statvfs(s.path.c_str(), &fs) == 0) {
      const std::uint64_t free_bytes = static_cast<std::uint64_t>(fs.f_bavail) * fs.f_frsize;
      // Rows staged in memory will need room too (before compression).
      if (free_bytes < s.options.min_free_bytes + s.staged_bytes()) {
        close("disk full: " + format_bytes(free_bytes) + " free on the session's file system, " +
              "below the minimum of " + format_bytes(s.options.min_free_bytes));
        return false;
      }
    }
  }
  if (std::chrono::steady_clock::now() - s.last_flush >= s.options.flush_interval) {
    const h5::QuietErrors quiet;
    s.guarded([&] { s.flush_now(Column::Tail::kWholeChunksIfCompressed); });
  }
  return true;
}

void SessionWriter::flush() {
  State& s = *s_;
  s.require_writable();
  const h5::QuietErrors quiet;
  s.guarded([&] { s.flush_now(Column::Tail::kAll); });
}

void SessionWriter::set_device_stats(const SessionDeviceStats& stats) {
  s_->device = stats;
}

bool SessionWriter::close(const std::string& end_reason) {
  State& s = *s_;
  if (s.closed) return s.close_ok;
  s.closed = true;
  s.end_reason = end_reason;
  const h5::QuietErrors quiet;
  bool ok = true;
  const auto note = [&](const std::string& what) {
    ok = false;
    if (!s.close_error.empty()) s.close_error += "; ";
    s.close_error += what;
  };
  if (!s.failure.empty()) note("earlier write error: " + s.failure);
  const auto attempt = [&](auto&& step) {
    try {
      step();
    } catch (const std::exception& e) {
      const std::string plain = plain_write_error(e.what());
      if (s.failure.empty()) s.failure = plain;
      note(plain);
    }
  };
  if (s.failure.empty()) attempt([&] { s.flush_now(Column::Tail::kAll); });
  if (!s.failure.empty()) {
    bool rolled_back = true;
    for (Column* c : s.all_columns()) rolled_back = c->roll_back() && rolled_back;
    if (!rolled_back) {
      note(plain_write_error(
          "shrinking to the flushed rows failed (HDF5: " + h5::take_error_stack().message + ")"));
    }
  }
  // Even after a write error: the attributes exist since creation, and
  // rewriting their fixed-size values is allowed while SWMR writing and needs
  // no new file space, so this may still reach the disk at H5Fclose.
  attempt([&] {
    s.write_fixed_root_attr(session::kAttrEndReason, s.end_reason_type.get(), kEndReasonBytes,
                            end_reason);
    s.write_fixed_root_attr(session::kAttrClosedUtc, s.utc_type.get(), kUtcBytes,
                            session::utc_now_iso8601());
  });
  attempt([&] {
    const Handle dev = h5::own_group(H5Gopen2(s.file.get(), session::kDeviceGroup, H5P_DEFAULT),
                                     s.path, "opening /device");
    s.write_device_attrs(dev.get(), s.device, /*create=*/false);
  });
  if (!s.close_handles()) {
    note(plain_write_error(
        s.path + ": closing the file failed (HDF5: " + h5::take_error_stack().message + ")"));
  }
  if (ok && s.options.fsync) {
    // H5Fclose wrote the final superblock (status flag cleared); make it durable.
    const int fd = ::open(s.path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd >= 0) {
      (void)::fsync(fd);
      ::close(fd);
    }
  }
  s.close_ok = ok;
  return ok;
}

const std::string& SessionWriter::path() const {
  return s_->path;
}
bool SessionWriter::is_open() const {
  return !s_->closed;
}
std::int64_t SessionWriter::frames_written() const {
  return s_->frames;
}
std::int64_t SessionWriter::raw_frames_written() const {
  return s_->raw_frames;
}
std::int64_t SessionWriter::frames_flushed() const {
  return s_->frames_flushed;
}
std::int64_t SessionWriter::raw_frames_flushed() const {
  return s_->raw_frames_flushed;
}
std::int64_t SessionWriter::events_written() const {
  return s_->events;
}
const std::string& SessionWriter::end_reason() const {
  return s_->end_reason;
}
const std::string& SessionWriter::close_error() const {
  return s_->close_error;
}

std::uint64_t SessionWriter::bytes_on_disk() const {
  if (s_->file) {
    hsize_t size = 0;
    const h5::QuietErrors quiet;
    if (H5Fget_filesize(s_->file.get(), &size) >= 0) return size;
  }
  std::error_code ec;
  const auto size = std::filesystem::file_size(s_->path, ec);
  return ec ? 0 : size;
}

}  // namespace metrack::io
