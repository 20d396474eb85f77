#include "io/session_h5/session_reader.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>

#include "core/error.h"
#include "core/plausible_range.h"
#include "io/session_h5/h5_util.h"
#include "io/session_h5/session_format.h"

namespace metrack::io {

using h5::Handle;

struct SessionReader::File {
  Handle file;
};

namespace {

// Rows are read in blocks so that read_all() needs little memory beyond its
// result, even for an hour-long session.
constexpr hsize_t kReadBlockRows = 4096;

using h5::damaged;
using h5::detail_of;
using h5::ForeignLayout;
using h5::read_rows;
using h5::StoredType;

// The type every dataset of the layout is stored as (docs/user/formats/session-format.md).
StoredType stored_type_of(const char* name) {
  const std::string n = name;
  if (n == session::kEndSample) return {H5T_INTEGER, 8, "int64"};
  if (n == session::kReason) return {H5T_INTEGER, 1, "uint8"};
  if (n == session::kEventLabel)
    return {H5T_STRING, session::kEventLabelBytes, "a 128-byte string"};
  if (n == session::kRawSamples) return {H5T_FLOAT, 4, "float32"};
  return {H5T_FLOAT, 8, "float64"};
}

// Opens `name`, checks its stored type and that its dims after the first are
// `row_dims`.
Handle open_rows(hid_t file, const char* name, const std::vector<hsize_t>& row_dims,
                 const std::string& path, hsize_t* rows) {
  return h5::open_rows(file, name, row_dims, stored_type_of(name), "a metrack session", path, rows);
}

// Reads `rows` frame-major rows of `width` values from row `first_row` on,
// in blocks; `sink(i, row)` receives each row (i counted from first_row).
template <typename T, typename Sink>
void read_frame_major(hid_t file, const char* name, const std::vector<hsize_t>& row_dims,
                      hid_t mem_type, hsize_t rows, const std::string& path, Sink&& sink,
                      hsize_t first_row = 0) {
  hsize_t available = 0;
  const Handle ds = open_rows(file, name, row_dims, path, &available);
  hsize_t width = 1;
  for (const hsize_t d : row_dims) width *= d;
  std::vector<T> block(static_cast<std::size_t>(std::min(rows, kReadBlockRows) * width));
  for (hsize_t first = 0; first < rows; first += kReadBlockRows) {
    const hsize_t n = std::min(kReadBlockRows, rows - first);
    read_rows(ds.get(), first_row + first, n, row_dims, mem_type, block.data(), path, name);
    for (hsize_t r = 0; r < n; ++r) sink(first + r, block.data() + r * width);
  }
}

// A [frame][pair] dataset on disk -> [pair][frame] in memory.
std::vector<std::vector<double>> read_per_pair(hid_t file, const char* name, std::size_t pairs,
                                               hsize_t rows, const std::string& path) {
  std::vector<std::vector<double>> out(pairs, std::vector<double>(static_cast<std::size_t>(rows)));
  read_frame_major<double>(file, name, {static_cast<hsize_t>(pairs)}, H5T_NATIVE_DOUBLE, rows, path,
                           [&](hsize_t i, const double* row) {
                             for (std::size_t p = 0; p < pairs; ++p) out[p][i] = row[p];
                           });
  return out;
}

// Counts metrack never writes more of (a rig of 64 interface inputs, 32 coils).
constexpr double kMaxInputChannels = 1024;
constexpr double kMaxCoils = 256;
constexpr std::size_t kMaxPairs = 4096;
// How far the raw samples may run past the last frame's end, in seconds.
constexpr double kRawSlackS = 10.0;

std::string number_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// A name as a message shows it: printable ASCII, other bytes as \xHH.
std::string printable(const std::string& s) {
  std::string out;
  for (const unsigned char c : s) {
    if (c >= 0x20 && c < 0x7f) {
      out += static_cast<char>(c);
    } else {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02X", c);
      out += buf;
    }
  }
  return out;
}

// An integer root attribute inside [min, max].
int check_count(std::int64_t value, const char* name, double min, double max,
                const std::string& path) {
  if (static_cast<double>(value) < min || static_cast<double>(value) > max)
    throw Error(path + ": the root attribute " + name + " is " + std::to_string(value) +
                ", outside [" + number_text(min) + ", " + number_text(max) + "]");
  return static_cast<int>(value);
}

// The pair names label every per-pair column: non-empty, printable ASCII
// without spaces, commas or quotes (as the rig's "A0-S0"), and unique.
void check_pair_names(const std::vector<std::string>& names, const std::string& path) {
  if (names.empty() || names.size() > kMaxPairs)
    throw Error(path + ": the root attribute pair_names holds " + std::to_string(names.size()) +
                " names (1 to " + std::to_string(kMaxPairs) + ")");
  for (std::size_t i = 0; i < names.size(); ++i) {
    const std::string& n = names[i];
    const bool ok = !n.empty() && n.size() <= 64 &&
                    std::all_of(n.begin(), n.end(), [](char c) {
                      return c > 0x20 && c < 0x7f && c != ',' && c != '"' && c != '\'';
                    });
    if (!ok)
      throw Error(path + ": the root attribute pair_names[" + std::to_string(i) + "] is \"" +
                  printable(n) + "\" (a pair name is 1 to 64 printable ASCII characters "
                  "without spaces, commas or quotes, as the rig names it)");
    for (std::size_t j = 0; j < i; ++j)
      if (names[j] == n)
        throw Error(path + ": the root attribute pair_names names \"" + n + "\" twice (" +
                    std::to_string(j) + " and " + std::to_string(i) + ")");
  }
}

}  // namespace

SessionReader::SessionReader(SessionReader&&) noexcept = default;
SessionReader& SessionReader::operator=(SessionReader&&) noexcept = default;
SessionReader::~SessionReader() = default;

namespace {

// /device (docs/user/formats/session-format.md): every attribute present,
// latencies NaN or 0 to 60 s, counts -1 (unknown) or more.
SessionDeviceStats read_device_stats(hid_t f, const std::string& path) {
  const Handle dev =
      h5::own_group(H5Gopen2(f, session::kDeviceGroup, H5P_DEFAULT), path, "opening /device");
  SessionDeviceStats d;
  const auto latency = [&](const char* name) {
    const double v = h5::read_double_attr(dev.get(), name, path);
    if (!std::isnan(v) && !(v >= 0.0 && v <= 60.0))
      throw Error(path + ": /device attribute " + std::string(name) + " is " + std::to_string(v) +
                  " s (NaN or 0 to 60 s)");
    return v;
  };
  const auto count = [&](const char* name) {
    const std::int64_t v = h5::read_int_attr(dev.get(), name, path);
    if (v < -1)
      throw Error(path + ": /device attribute " + std::string(name) + " is " + std::to_string(v) +
                  " (-1 = unknown, else a count)");
    return v;
  };
  d.input_latency_s = latency(session::kDevInputLatency);
  d.output_latency_s = latency(session::kDevOutputLatency);
  d.loopback_offset_samples = h5::read_double_attr(dev.get(), session::kDevLoopbackOffset, path);
  d.input_overflows = count(session::kDevInputOverflows);
  d.output_underflows = count(session::kDevOutputUnderflows);
  d.dropped_frames = count(session::kDevDroppedFrames);
  return d;
}

// /stimulus: coils_driven 0 or 1, a channel of -1 (none) to 1023, an RMS of
// 0 to 100 V (core/plausible_range.h's drive_rms_v).
SessionStimulus read_stimulus(hid_t f, const std::string& path) {
  const Handle st =
      h5::own_group(H5Gopen2(f, session::kStimulusGroup, H5P_DEFAULT), path, "opening /stimulus");
  SessionStimulus s;
  const std::int64_t driven = h5::read_int_attr(st.get(), session::kStimCoilsDriven, path);
  const std::int64_t channel = h5::read_int_attr(st.get(), session::kStimHelmholtzChannel, path);
  const double rms = h5::read_double_attr(st.get(), session::kStimHelmholtzRms, path);
  if (driven != 0 && driven != 1)
    throw Error(path + ": /stimulus attribute coils_driven is " + std::to_string(driven) +
                " (0 or 1)");
  if (channel < -1 || channel >= kMaxInputChannels)
    throw Error(path + ": /stimulus attribute helmholtz_output_channel is " +
                std::to_string(channel) + " (-1 = none, else 0 to 1023)");
  check_range(range::kDriveRmsV, rms, path + ": /stimulus attribute helmholtz_noise_rms_v");
  s.coils_driven = driven == 1;
  s.helmholtz_output_channel = static_cast<int>(channel);
  s.helmholtz_noise_rms_v = rms;
  return s;
}

}  // namespace

SessionReader::SessionReader(const std::string& path)
    : path_(path), file_(std::make_unique<File>()) {
  file_->file = h5::open_for_reading(path, "a metrack session", &recovered_);
  const h5::QuietErrors quiet;
  const hid_t f = file_->file.get();

  // Identity first: a foreign HDF5 file is "not a metrack session", not damaged.
  std::optional<std::string> format;
  try {
    format = h5::read_string_attr(f, session::kAttrFormat, path);
  } catch (const Error& e) {
    // A foreign file's root is readable (its attribute is merely missing): a
    // root that cannot be read is damage.
    damaged(path, "cannot read its format attribute: " + detail_of(path, e));
  }
  if (!format) throw Error(path + ": not a metrack session (format attribute missing)");
  format_ = *format;
  if (format_.rfind(session::kFormatPrefix, 0) != 0) {
    throw Error(path + ": not a metrack session (format is \"" + format_ + "\")");
  }
  if (format_ != session::kFormat) {
    throw Error(path + ": unsupported session format \"" + format_ + "\" (this metrack reads " +
                session::kFormat + ")");
  }

  try {
    const auto str = [&](hid_t obj, const char* name) {
      return h5::read_string_attr(obj, name, path).value_or("");
    };
    // The root attributes size every dataset: each is checked before it is
    // used (check_count, check_range, check_pair_names).
    layout_.sample_rate_hz =
        check_range(range::kSampleRateHz, h5::read_double_attr(f, session::kAttrSampleRate, path),
                    path + ": the root attribute sample_rate_hz");
    layout_.frame_size = check_count(h5::read_int_attr(f, session::kAttrFrameSize, path),
                                     session::kAttrFrameSize, range::kFrameSize.min,
                                     range::kFrameSize.max, path);
    layout_.input_channels = check_count(h5::read_int_attr(f, session::kAttrInputChannels, path),
                                         session::kAttrInputChannels, 1, kMaxInputChannels, path);
    layout_.coils = check_count(h5::read_int_attr(f, session::kAttrCoilCount, path),
                                session::kAttrCoilCount, 1, kMaxCoils, path);
    layout_.device_input_channels =
        h5::has_attr(f, session::kAttrDeviceInputChannels)
            ? check_count(h5::read_int_attr(f, session::kAttrDeviceInputChannels, path),
                          session::kAttrDeviceInputChannels, layout_.input_channels,
                          kMaxInputChannels, path)
            : layout_.input_channels;
    layout_.pair_names = h5::read_string_array_attr(f, session::kAttrPairNames, path);
    check_pair_names(layout_.pair_names, path);
    layout_.raw = h5::link_exists(f, session::kRawSamples);
    layout_.rig_json = h5::read_string_dataset(f, session::kRigJson, path);
    if (h5::link_exists(f, session::kCalibrationJson))
      layout_.calibration_json = h5::read_string_dataset(f, session::kCalibrationJson, path);
    layout_.estimator = h5::read_string_attr(f, session::kAttrEstimator, path).value_or("paper");
    if (layout_.estimator != "paper" && layout_.estimator != "precise")
      throw Error(path + ": the root attribute estimator is \"" + printable(layout_.estimator) +
                  "\" (metrack writes \"paper\" or \"precise\")");
    created_utc_ = str(f, session::kAttrCreatedUtc);
    end_reason_ = str(f, session::kAttrEndReason);
    closed_utc_ = str(f, session::kAttrClosedUtc);

    const Handle meta =
        h5::own_group(H5Gopen2(f, session::kMetadataGroup, H5P_DEFAULT), path, "opening /metadata");
    metadata_.subject = str(meta.get(), session::kMetaSubject);
    metadata_.task = str(meta.get(), session::kMetaTask);
    metadata_.operator_name = str(meta.get(), session::kMetaOperator);
    metadata_.notes = str(meta.get(), session::kMetaNotes);
    metadata_.start_time_utc = str(meta.get(), session::kMetaStartTime);
    metadata_.software_version = str(meta.get(), session::kMetaSoftwareVersion);
    metadata_.source = str(meta.get(), session::kMetaSource);
    if (h5::link_exists(f, session::kDeviceGroup)) device_stats_ = read_device_stats(f, path);
    if (h5::link_exists(f, session::kStimulusGroup)) layout_.stimulus = read_stimulus(f, path);

    const auto P = static_cast<hsize_t>(layout_.pairs());
    const auto C = static_cast<hsize_t>(layout_.coils);
    const std::pair<const char*, std::vector<hsize_t>> frame_sets[] = {
        {session::kEndSample, {}},          {session::kTime, {}},
        {session::kDistance, {P}},          {session::kReason, {P}},
        {session::kFieldMatrix, {P, 3, 3}}, {session::kPhaseResidual, {P}},
        {session::kCoilCurrent, {C, 2}},    {session::kReferenceDistance, {P}}};
    hsize_t frames = std::numeric_limits<hsize_t>::max();
    for (const auto& [name, row_dims] : frame_sets) {
      hsize_t rows = 0;
      open_rows(f, name, row_dims, path, &rows);
      frames = std::min(frames, rows);
    }
    has_pose_ =
        h5::link_exists(f, session::kPosePosition) && h5::link_exists(f, session::kPoseRotation);
    if (has_pose_) {
      hsize_t rows = 0;
      open_rows(f, session::kPosePosition, {P, 3}, path, &rows);
      frames = std::min(frames, rows);
      open_rows(f, session::kPoseRotation, {P, 3, 3}, path, &rows);
      frames = std::min(frames, rows);
    }
    frame_count_ = static_cast<std::int64_t>(frames);
    if (layout_.raw) {
      hsize_t rows = 0;
      open_rows(f, session::kRawSamples, {static_cast<hsize_t>(layout_.input_channels)}, path,
                &rows);
      raw_frame_count_ = static_cast<std::int64_t>(rows);
    }
    hsize_t times = 0, labels = 0;
    open_rows(f, session::kEventTime, {}, path, &times);
    open_rows(f, session::kEventLabel, {}, path, &labels);
    event_count_ = static_cast<std::int64_t>(std::min(times, labels));
  } catch (const ForeignLayout&) {
    throw;
  } catch (const Error& e) {
    damaged(path, detail_of(path, e));
  }
  check_frames_and_events();
}

// The per-frame and event times every command relies on (docs/user/formats/
// session-format.md, "What every reader checks"): finite, in range and
// strictly increasing; the frame ends increasing and covered by the raw
// samples' count. About 16 bytes a frame, read once.
void SessionReader::check_frames_and_events() const {
  const h5::QuietErrors quiet;
  const hid_t f = file_->file.get();
  const auto F = static_cast<hsize_t>(frame_count_);
  std::vector<double> time(static_cast<std::size_t>(F));
  std::vector<std::int64_t> end(static_cast<std::size_t>(F));
  try {
    read_frame_major<double>(f, session::kTime, {}, H5T_NATIVE_DOUBLE, F, path_,
                             [&](hsize_t i, const double* row) { time[i] = *row; });
    read_frame_major<std::int64_t>(f, session::kEndSample, {}, H5T_NATIVE_INT64, F, path_,
                                   [&](hsize_t i, const std::int64_t* row) { end[i] = *row; });
  } catch (const Error& e) {
    damaged(path_, detail_of(path_, e));
  }
  for (std::size_t i = 0; i < time.size(); ++i) {
    const std::string at =
        path_ + ": " + session::kTime + "[" + std::to_string(i) + "]";
    check_range(range::kTimeS, time[i], at);
    if (i > 0 && !(time[i] > time[i - 1]))
      throw Error(at + " = " + number_text(time[i]) + " s is not after the frame before it (" +
                  number_text(time[i - 1]) + " s): frame times must increase strictly");
    if (end[i] <= 0 || (i > 0 && end[i] <= end[i - 1]))
      throw Error(path_ + ": " + session::kEndSample + "[" + std::to_string(i) + "] = " +
                  std::to_string(end[i]) +
                  " does not follow the frame before it: frame ends must increase strictly");
  }
  // The raw samples end where the frames do (the last frame's window ends at
  // most one hop before the last sample; the writer's raw chunks may lag the
  // frames of a recovered file): a count far past the frames' span is damage.
  if (layout_.raw && F > 0) {
    const double slack = kRawSlackS * layout_.sample_rate_hz + layout_.frame_size;
    if (static_cast<double>(raw_frame_count_) > static_cast<double>(end.back()) + slack)
      throw Error(path_ + ": " + session::kRawSamples + " holds " +
                  std::to_string(raw_frame_count_) + " sample instants, but the frames end at "
                  "sample " + std::to_string(end.back()) + " (" + number_text(time.back()) +
                  " s at " + number_text(layout_.sample_rate_hz) +
                  " Hz): more samples than the recording's span (a damaged or edited file)");
  }
  check_distances();
  (void)read_events();  // checks every event's time
}

void SessionReader::check_distances() const {
  const h5::QuietErrors quiet;
  const hid_t f = file_->file.get();
  const auto F = static_cast<hsize_t>(frame_count_);
  const auto P = static_cast<std::size_t>(layout_.pairs());
  const std::vector<hsize_t> row{static_cast<hsize_t>(P)};
  std::string bad;  // the first value out of range
  const auto check = [&](const char* name, hsize_t i, std::size_t p, double v, const char* note) {
    if (!bad.empty() || in_range(range::kDistanceM, v)) return;
    bad = path_ + ": " + name + "[frame " + std::to_string(i) + ", pair " + layout_.pair_names[p] +
          "]" + note + ": " + number_text(v) + " is outside the plausible range of distance_m, " +
          describe_range(range::kDistanceM);
  };
  try {
    std::vector<std::uint8_t> reason(static_cast<std::size_t>(F) * P);
    read_frame_major<std::uint8_t>(f, session::kReason, row, H5T_NATIVE_UINT8, F, path_,
                                   [&](hsize_t i, const std::uint8_t* r) {
                                     std::copy_n(r, P, reason.begin() + i * P);
                                   });
    read_frame_major<double>(f, session::kDistance, row, H5T_NATIVE_DOUBLE, F, path_,
                             [&](hsize_t i, const double* d) {
                               for (std::size_t p = 0; p < P; ++p)
                                 if (reason[i * P + p] == 0)
                                   check(session::kDistance, i, p, d[p], " (marked valid)");
                             });
    read_frame_major<double>(f, session::kReferenceDistance, row, H5T_NATIVE_DOUBLE, F, path_,
                             [&](hsize_t i, const double* r) {
                               for (std::size_t p = 0; p < P; ++p)
                                 if (!std::isnan(r[p])) check(session::kReferenceDistance, i, p, r[p], "");
                             });
  } catch (const ForeignLayout&) {
    throw;
  } catch (const Error& e) {
    damaged(path_, detail_of(path_, e));
  }
  if (!bad.empty()) throw Error(bad);
}

std::vector<std::vector<double>> SessionReader::read_reference_distances() const {
  const h5::QuietErrors quiet;
  try {
    return read_per_pair(file_->file.get(), session::kReferenceDistance,
                         static_cast<std::size_t>(layout_.pairs()),
                         static_cast<hsize_t>(frame_count_), path_);
  } catch (const Error& e) {
    damaged(path_, detail_of(path_, e));
  }
}

SessionData SessionReader::read_frame_results() const {
  SessionWindow window = read_frames(0, frame_count_);
  SessionData s;
  s.layout = layout_;
  s.metadata = metadata_;
  s.time_s = std::move(window.time_s);
  s.distance_m = std::move(window.distance_m);
  s.reason = std::move(window.reason);
  s.reference_distance_m = std::move(window.reference_distance_m);
  s.events = read_events();
  s.end_reason = end_reason_;
  s.closed_cleanly = closed_cleanly();
  s.recovered = recovered_;
  s.created_utc = created_utc_;
  return s;
}

std::vector<std::vector<double>> SessionReader::read_pose_rotations(
    const std::vector<int>& pairs) const {
  const int P = layout_.pairs();
  for (const int p : pairs)
    if (p < 0 || p >= P)
      throw Error(path_ + ": no pair " + std::to_string(p) + " (the session has " +
                  std::to_string(P) + ")");
  std::vector<std::vector<double>> out(pairs.size());
  if (!has_pose_) return out;
  const h5::QuietErrors quiet;
  const auto F = static_cast<hsize_t>(frame_count_);
  for (auto& o : out) o.resize(static_cast<std::size_t>(F) * 9);
  try {
    read_frame_major<double>(file_->file.get(), session::kPoseRotation,
                             {static_cast<hsize_t>(P), 3, 3}, H5T_NATIVE_DOUBLE, F, path_,
                             [&](hsize_t i, const double* row) {
                               for (std::size_t k = 0; k < pairs.size(); ++k)
                                 std::copy_n(row + 9 * pairs[k], 9, out[k].begin() + 9 * i);
                             });
  } catch (const Error& e) {
    damaged(path_, detail_of(path_, e));
  }
  return out;
}

SessionData SessionReader::read_all() const {
  const h5::QuietErrors quiet;
  const hid_t f = file_->file.get();
  const std::string& path = path_;
  const auto F = static_cast<hsize_t>(frame_count_);
  const auto P = static_cast<std::size_t>(layout_.pairs());
  const auto C = static_cast<std::size_t>(layout_.coils);
  const auto hP = static_cast<hsize_t>(P);
  const auto hC = static_cast<hsize_t>(C);
  const auto nF = static_cast<std::size_t>(F);

  SessionData d;
  d.layout = layout_;
  d.metadata = metadata_;
  d.end_reason = end_reason_;
  d.closed_cleanly = closed_cleanly();
  d.recovered = recovered_;
  d.created_utc = created_utc_;
  try {
    d.end_sample.resize(nF);
    read_frame_major<std::int64_t>(
        f, session::kEndSample, {}, H5T_NATIVE_INT64, F, path,
        [&](hsize_t i, const std::int64_t* row) { d.end_sample[i] = *row; });
    d.time_s.resize(nF);
    read_frame_major<double>(f, session::kTime, {}, H5T_NATIVE_DOUBLE, F, path,
                             [&](hsize_t i, const double* row) { d.time_s[i] = *row; });

    d.distance_m = read_per_pair(f, session::kDistance, P, F, path);
    d.phase_residual_rad = read_per_pair(f, session::kPhaseResidual, P, F, path);
    d.reference_distance_m = read_per_pair(f, session::kReferenceDistance, P, F, path);

    d.reason.assign(P, std::vector<std::uint8_t>(nF));
    read_frame_major<std::uint8_t>(f, session::kReason, {hP}, H5T_NATIVE_UINT8, F, path,
                                   [&](hsize_t i, const std::uint8_t* row) {
                                     for (std::size_t p = 0; p < P; ++p) d.reason[p][i] = row[p];
                                   });

    d.field_matrix.assign(P, std::vector<double>(nF * 9));
    read_frame_major<double>(f, session::kFieldMatrix, {hP, 3, 3}, H5T_NATIVE_DOUBLE, F, path,
                             [&](hsize_t i, const double* row) {
                               for (std::size_t p = 0; p < P; ++p) {
                                 std::copy_n(row + 9 * p, 9, d.field_matrix[p].begin() + 9 * i);
                               }
                             });

    if (has_pose_) {
      const auto per_pair = [&](const char* name, std::size_t width, std::vector<hsize_t> dims) {
        std::vector<std::vector<double>> out(P, std::vector<double>(nF * width));
        read_frame_major<double>(
            f, name, dims, H5T_NATIVE_DOUBLE, F, path, [&](hsize_t i, const double* row) {
              for (std::size_t p = 0; p < P; ++p)
                std::copy_n(row + width * p, width, out[p].begin() + width * i);
            });
        return out;
      };
      d.pose_position_m = per_pair(session::kPosePosition, 3, {hP, 3});
      d.pose_rotation = per_pair(session::kPoseRotation, 9, {hP, 3, 3});
    }

    d.coil_current_a.assign(C, std::vector<std::complex<double>>(nF));
    read_frame_major<double>(f, session::kCoilCurrent, {hC, 2}, H5T_NATIVE_DOUBLE, F, path,
                             [&](hsize_t i, const double* row) {
                               for (std::size_t c = 0; c < C; ++c) {
                                 d.coil_current_a[c][i] = {row[2 * c], row[2 * c + 1]};
                               }
                             });
  } catch (const Error& e) {
    damaged(path, detail_of(path, e));
  }
  d.events = read_events();
  return d;
}

SessionWindow SessionReader::read_frames(std::int64_t first_frame, std::int64_t frames) const {
  const h5::QuietErrors quiet;
  const hid_t f = file_->file.get();
  const auto P = static_cast<std::size_t>(layout_.pairs());
  const std::int64_t first = std::clamp<std::int64_t>(first_frame, 0, frame_count_);
  const std::int64_t count = std::clamp<std::int64_t>(frames, 0, frame_count_ - first);
  const auto n = static_cast<std::size_t>(count);
  const auto h_first = static_cast<hsize_t>(first), h_count = static_cast<hsize_t>(count);
  SessionWindow w;
  w.first_frame = first;
  w.time_s.resize(n);
  w.distance_m.assign(P, std::vector<double>(n));
  w.reference_distance_m.assign(P, std::vector<double>(n));
  w.reason.assign(P, std::vector<std::uint8_t>(n));
  if (n == 0) return w;
  try {
    read_frame_major<double>(
        f, session::kTime, {}, H5T_NATIVE_DOUBLE, h_count, path_,
        [&](hsize_t i, const double* row) { w.time_s[i] = *row; }, h_first);
    const auto per_pair = [&](const char* name, std::vector<std::vector<double>>& out) {
      read_frame_major<double>(
          f, name, {static_cast<hsize_t>(P)}, H5T_NATIVE_DOUBLE, h_count, path_,
          [&](hsize_t i, const double* row) {
            for (std::size_t p = 0; p < P; ++p) out[p][i] = row[p];
          },
          h_first);
    };
    per_pair(session::kDistance, w.distance_m);
    per_pair(session::kReferenceDistance, w.reference_distance_m);
    read_frame_major<std::uint8_t>(
        f, session::kReason, {static_cast<hsize_t>(P)}, H5T_NATIVE_UINT8, h_count, path_,
        [&](hsize_t i, const std::uint8_t* row) {
          for (std::size_t p = 0; p < P; ++p) w.reason[p][i] = row[p];
        },
        h_first);
  } catch (const Error& e) {
    damaged(path_, detail_of(path_, e));
  }
  return w;
}

SessionPoseWindow SessionReader::read_poses(std::int64_t first_frame, std::int64_t frames) const {
  const h5::QuietErrors quiet;
  const hid_t f = file_->file.get();
  const auto P = static_cast<std::size_t>(layout_.pairs());
  const std::int64_t first = std::clamp<std::int64_t>(first_frame, 0, frame_count_);
  const std::int64_t count = std::clamp<std::int64_t>(frames, 0, frame_count_ - first);
  const auto n = static_cast<std::size_t>(count);
  SessionPoseWindow w;
  w.first_frame = first;
  if (!has_pose_) return w;
  const auto hP = static_cast<hsize_t>(P);
  const auto per_pair = [&](const char* name, std::size_t width, std::vector<hsize_t> dims) {
    std::vector<std::vector<double>> out(P, std::vector<double>(n * width));
    if (n == 0) return out;
    read_frame_major<double>(
        f, name, dims, H5T_NATIVE_DOUBLE, static_cast<hsize_t>(count), path_,
        [&](hsize_t i, const double* row) {
          for (std::size_t p = 0; p < P; ++p) std::copy_n(row + width * p, width, out[p].begin() + width * i);
        },
        static_cast<hsize_t>(first));
    return out;
  };
  try {
    w.position_m = per_pair(session::kPosePosition, 3, {hP, 3});
    w.rotation = per_pair(session::kPoseRotation, 9, {hP, 3, 3});
  } catch (const Error& e) {
    damaged(path_, detail_of(path_, e));
  }
  return w;
}

std::vector<SessionEvent> SessionReader::read_events() const {
  const h5::QuietErrors quiet;
  const hid_t f = file_->file.get();
  const auto E = static_cast<hsize_t>(event_count_);
  std::vector<SessionEvent> events(static_cast<std::size_t>(E));
  try {
    read_frame_major<double>(f, session::kEventTime, {}, H5T_NATIVE_DOUBLE, E, path_,
                             [&](hsize_t i, const double* t) { events[i].time_s = *t; });
    const Handle ds = h5::own_dataset(H5Dopen2(f, session::kEventLabel, H5P_DEFAULT), path_,
                                      "opening /events/label");
    const Handle type = h5::own_type(H5Dget_type(ds.get()), path_, "reading /events/label");
    if (H5Tget_class(type.get()) != H5T_STRING || H5Tis_variable_str(type.get()) > 0) {
      throw Error(path_ + ": /events/label is not a fixed-length string");
    }
    const std::size_t size = H5Tget_size(type.get());
    const Handle mem = h5::fixed_string_type(size, path_);
    h5::check_status(H5Tset_cset(mem.get(), H5Tget_cset(type.get())), path_,
                     "reading /events/label");
    std::vector<char> buf(static_cast<std::size_t>(E) * size);
    read_rows(ds.get(), 0, E, {}, mem.get(), buf.data(), path_, session::kEventLabel);
    for (std::size_t i = 0; i < events.size(); ++i) {
      const char* p = buf.data() + i * size;
      events[i].label.assign(p, strnlen(p, size));
    }
  } catch (const Error& e) {
    damaged(path_, detail_of(path_, e));
  }
  // An event without a time cannot be placed: refused, not dropped.
  for (std::size_t i = 0; i < events.size(); ++i)
    check_range(range::kTimeS, events[i].time_s,
                path_ + ": " + session::kEventTime + "[" + std::to_string(i) + "] (event \"" +
                    printable(events[i].label) + "\")");
  return events;
}

std::int64_t SessionReader::read_raw(std::int64_t first_frame, std::int64_t frames,
                                     float* interleaved) const {
  if (!layout_.raw) throw Error(path_ + ": the session has no raw samples");
  if (first_frame < 0 || frames < 0) {
    throw Error(path_ + ": read_raw: negative position or count");
  }
  const std::int64_t n = std::clamp<std::int64_t>(raw_frame_count_ - first_frame, 0, frames);
  if (n == 0) return 0;
  const h5::QuietErrors quiet;
  try {
    const auto K = static_cast<hsize_t>(layout_.input_channels);
    hsize_t rows = 0;
    const Handle ds = open_rows(file_->file.get(), session::kRawSamples, {K}, path_, &rows);
    read_rows(ds.get(), static_cast<hsize_t>(first_frame), static_cast<hsize_t>(n), {K},
              H5T_NATIVE_FLOAT, interleaved, path_, session::kRawSamples);
  } catch (const Error& e) {
    damaged(path_, detail_of(path_, e));
  }
  return n;
}

}  // namespace metrack::io
