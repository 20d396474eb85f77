#include "io/session_h5/characterization_session.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <optional>
#include <system_error>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "io/json_text.h"
#include "io/session_h5/h5_util.h"
#include "io/session_h5/session_time.h"
#include "io/version.h"

namespace metrack::io {

namespace cs = characterization_session;
using h5::Column;
using h5::Handle;
using nlohmann::json;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr int kChannels = 2;
// Root attributes. Those written at close are fixed-size (created with the
// file: SWMR allows no new objects, and a variable-length string would go to
// the global heap, which SWMR writing does not cover).
constexpr const char* kAttrFormat = "format";
constexpr const char* kAttrSoftwareVersion = "software_version";
constexpr const char* kAttrCreatedUtc = "created_utc";
constexpr const char* kAttrEndReason = "end_reason";
constexpr const char* kAttrClosedUtc = "closed_utc";
constexpr const char* kAttrFrames = "frames";
constexpr std::size_t kEndReasonBytes = 512;
constexpr std::size_t kUtcBytes = 40;
// Attributes of /results, rewritten by finish().
constexpr const char* kAttrSampleRate = "sample_rate_hz";
constexpr const char* kAttrBin = "bin_hz";
constexpr const char* kAttrSegments = "segments";
// /raw/samples' column names.
constexpr const char* kAttrChannels = "channels";

constexpr int kRawDeflateLevel = 1;  // noisy floats: higher levels buy little
constexpr int kResultDeflateLevel = 4;
constexpr hsize_t kResultChunk = 8192;  // 64 KB of f64; a 4 s segment at 48 kHz has 96001 bins
constexpr hsize_t kFitJsonChunk = 4096;

// The setup's numbers, in file order: key (attribute and JSON), member.
struct NumberField {
  const char* key;
  double CharacterizationSetup::*member;
};
constexpr NumberField kNumbers[] = {
    {"sample_rate_hz", &CharacterizationSetup::sample_rate_hz},
    {"reference_sensitivity_v_per_t", &CharacterizationSetup::reference_sensitivity_v_per_t},
    {"sensor_full_scale_v", &CharacterizationSetup::sensor_full_scale_v},
    {"reference_full_scale_v", &CharacterizationSetup::reference_full_scale_v},
    {"coil_t_per_a", &CharacterizationSetup::coil_t_per_a},
    {"driver_a_per_v", &CharacterizationSetup::driver_a_per_v},
    {"noise_low_hz", &CharacterizationSetup::noise_low_hz},
    {"noise_high_hz", &CharacterizationSetup::noise_high_hz},
    {"noise_rms_v", &CharacterizationSetup::noise_rms_v},
    {"fade_s", &CharacterizationSetup::fade_s},
};
struct TextField {
  const char* key;
  std::string CharacterizationSetup::*member;
};
constexpr TextField kTexts[] = {
    {"element", &CharacterizationSetup::element},        {"source", &CharacterizationSetup::source},
    {"operator", &CharacterizationSetup::operator_name}, {"notes", &CharacterizationSetup::notes},
    {"start_utc", &CharacterizationSetup::start_utc},
};
constexpr const char* kCarriers = "carriers_hz";
constexpr const char* kCoilsDriven = "coils_driven";  // optional (metrack 0.3 on)

// "" when the setup is usable, else what is wrong with it.
std::string setup_problem(const CharacterizationSetup& s) {
  for (const auto& f : kNumbers) {
    const double v = s.*f.member;
    if (!std::isfinite(v))
      return std::string(f.key) + " is " + (std::isnan(v) ? "NaN" : "infinite");
    if (v < 0.0) return std::string(f.key) + " is negative";
  }
  if (!(s.sample_rate_hz > 0.0)) return "sample_rate_hz must be positive";
  if (!(s.sensor_full_scale_v > 0.0)) return "sensor_full_scale_v must be positive";
  if (!(s.reference_full_scale_v > 0.0)) return "reference_full_scale_v must be positive";
  for (const double c : s.carriers_hz)
    if (!std::isfinite(c) || !(c > 0.0)) return "carriers_hz holds a non-positive or NaN value";
  return "";
}

json setup_to_json(const CharacterizationSetup& s) {
  json j = json::object();
  for (const auto& f : kTexts) j[f.key] = s.*f.member;
  for (const auto& f : kNumbers) j[f.key] = s.*f.member;
  j[kCarriers] = s.carriers_hz;
  if (s.coils_driven) j[kCoilsDriven] = *s.coils_driven;
  return j;
}

const char* const kTransferNames[] = {cs::kFrequency, cs::kAsdMe,    cs::kAsdReference,
                                      cs::kTransfer,  cs::kAsdRatio, cs::kCoherence};

}  // namespace

// ---- writer -------------------------------------------------------------

struct CharacterizationSessionWriter::State {
  std::string path;
  CharacterizationSetup setup;
  Handle file;
  Handle end_reason_type, utc_type;
  int fd = -1;  // for fsync; owned by HDF5's sec2 driver
  Column raw;
  Column frequency, asd_me, asd_reference, transfer, ratio, coherence, fit_json;
  std::int64_t frames = 0, frames_flushed = 0;
  bool closed = false;
  bool results_stored = false;  // finish() stored every result (durable)
  std::string failure;          // first write error; the writer then only closes

  std::vector<Column*> result_columns() {
    return {&frequency, &asd_me, &asd_reference, &transfer, &ratio, &coherence, &fit_json};
  }

  void require_writable() const {
    if (closed) throw Error(path + ": characterization session already closed");
    if (!failure.empty())
      throw Error(path + ": characterization session failed earlier (" + failure +
                  "); only close() is possible");
  }
  template <typename F>
  void guarded(F&& f) {
    try {
      f();
    } catch (const std::exception& e) {
      if (failure.empty()) failure = e.what();
      throw;
    }
  }

  void create_contents() {
    const std::string& p = path;
    const hid_t root = file.get();
    const std::string now = session::utc_now_iso8601();
    if (setup.start_utc.empty()) setup.start_utc = now;
    h5::write_attr(root, kAttrFormat, std::string(kCharacterizationSessionFormat), p);
    h5::write_attr(root, kAttrSoftwareVersion, std::string(metrack::io::version_string()), p);
    h5::write_attr(root, kAttrCreatedUtc, now, p);
    for (const auto& f : kTexts) h5::write_attr(root, f.key, setup.*f.member, p);
    for (const auto& f : kNumbers) h5::write_attr(root, f.key, setup.*f.member, p);
    end_reason_type = h5::fixed_string_type(kEndReasonBytes, p);
    utc_type = h5::fixed_string_type(kUtcBytes, p);
    h5::create_fixed_string_attr(root, kAttrEndReason, end_reason_type.get(), kEndReasonBytes, p);
    h5::create_fixed_string_attr(root, kAttrClosedUtc, utc_type.get(), kUtcBytes, p);
    h5::write_attr(root, kAttrFrames, std::int64_t{-1}, p);
    h5::write_string_dataset(root, cs::kSetupJson, setup_to_json(setup).dump(2), p);

    h5::own_group(H5Gcreate2(root, cs::kRawGroup, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), p,
                  "creating /raw");
    const auto raw_chunk = static_cast<hsize_t>(
        std::max(1.0, std::round(cs::kRawChunkSeconds * setup.sample_rate_hz)));
    raw = Column(root, cs::kRawSamples, H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, sizeof(float) * kChannels,
                 {kChannels}, raw_chunk, kRawDeflateLevel, nullptr, p);
    {
      const Handle ds =
          h5::own_dataset(H5Dopen2(root, cs::kRawSamples, H5P_DEFAULT), p, "opening /raw/samples");
      h5::write_attr(ds.get(), kAttrChannels, std::vector<std::string>{"ME element", "reference"},
                     p);
    }

    const Handle results =
        h5::own_group(H5Gcreate2(root, cs::kResultsGroup, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), p,
                      "creating /results");
    h5::write_attr(results.get(), kAttrSampleRate, kNaN, p);
    h5::write_attr(results.get(), kAttrBin, kNaN, p);
    h5::write_attr(results.get(), kAttrSegments, std::int64_t{0}, p);
    const auto d = sizeof(double);
    const auto f64 = [&](const char* name, std::vector<hsize_t> row, std::size_t width) {
      return Column(root, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, d * width, std::move(row),
                    kResultChunk, kResultDeflateLevel, &kNaN, p);
    };
    frequency = f64(cs::kFrequency, {}, 1);
    asd_me = f64(cs::kAsdMe, {}, 1);
    asd_reference = f64(cs::kAsdReference, {}, 1);
    transfer = f64(cs::kTransfer, {2}, 2);
    ratio = f64(cs::kAsdRatio, {}, 1);
    coherence = f64(cs::kCoherence, {}, 1);
    fit_json = Column(root, cs::kFitJson, H5T_STD_U8LE, H5T_NATIVE_UINT8, 1, {}, kFitJsonChunk,
                      kResultDeflateLevel, nullptr, p);
  }

  void flush_now() {
    raw.write_staged(path);
    for (Column* c : result_columns()) c->write_staged(path);
    raw.flush(path);
    for (Column* c : result_columns()) c->flush(path);
    h5::check_status(H5Fflush(file.get(), H5F_SCOPE_LOCAL), path, "flushing the file");
    if (fd >= 0 && ::fsync(fd) != 0) throw Error(path + ": fsync failed: " + std::strerror(errno));
    // Results become durable only once finish() has stored all of them:
    // until then a failure rolls them back to none (all or nothing).
    raw.mark_durable();
    frames_flushed = static_cast<std::int64_t>(raw.rows_on_disk());
  }

  void write_results_attrs(double sample_rate_hz, double bin_hz, std::int64_t segments) {
    const Handle results = h5::own_group(H5Gopen2(file.get(), cs::kResultsGroup, H5P_DEFAULT), path,
                                         "opening /results");
    const auto rewrite = [&](const char* name, hid_t type, const void* value) {
      const Handle attr = h5::own_attr(H5Aopen(results.get(), name, H5P_DEFAULT), path,
                                       std::string("attribute /results ") + name);
      h5::check_status(H5Awrite(attr.get(), type, value), path,
                       std::string("writing attribute /results ") + name);
    };
    rewrite(kAttrSampleRate, H5T_NATIVE_DOUBLE, &sample_rate_hz);
    rewrite(kAttrBin, H5T_NATIVE_DOUBLE, &bin_hz);
    rewrite(kAttrSegments, H5T_NATIVE_INT64, &segments);
  }

  bool close_handles() {
    bool ok = raw.close() >= 0;
    for (Column* c : result_columns()) ok = c->close() >= 0 && ok;
    ok = end_reason_type.close() >= 0 && ok;
    ok = utc_type.close() >= 0 && ok;
    ok = file.close() >= 0 && ok;
    fd = -1;
    return ok;
  }
};

CharacterizationSessionWriter::CharacterizationSessionWriter(const std::string& path,
                                                             const CharacterizationSetup& setup)
    : s_(std::make_unique<State>()) {
  const std::string problem = setup_problem(setup);
  if (!problem.empty())
    throw Error(path + ": cannot record a characterization session: setup " + problem);
  s_->path = path;
  s_->setup = setup;
  const h5::QuietErrors quiet;
  s_->file =
      h5::create_new_file(path, "a characterization session", "the characterization session");
  s_->fd = h5::start_swmr_writing(
      s_->file.get(), path, [&] { s_->create_contents(); },
      [&] {
        s_->raw.reopen(s_->file.get(), path);
        for (Column* c : s_->result_columns()) c->reopen(s_->file.get(), path);
      },
      [&] { s_->close_handles(); });
}

CharacterizationSessionWriter::~CharacterizationSessionWriter() {
  if (s_ && !s_->closed) {
    try {
      close("not finished");
    } catch (...) {  // NOLINT(bugprone-empty-catch): a destructor never throws
    }
  }
}

void CharacterizationSessionWriter::append(const float* interleaved, std::size_t frames) {
  State& s = *s_;
  s.require_writable();
  if (frames == 0) return;
  const h5::QuietErrors quiet;
  s.guarded([&] {
    s.raw.stage(interleaved, frames);
    // Whole chunks only: each raw chunk is then compressed and written once.
    if (s.raw.chunk_ready()) s.raw.write_staged(s.path, Column::Tail::kWholeChunks);
    // Faster than real time the chunks of one flush interval would overflow
    // the chunk cache (see Column::flush_due).
    if (s.raw.flush_due()) s.flush_now();
  });
  s.frames += static_cast<std::int64_t>(frames);
}

void CharacterizationSessionWriter::flush() {
  State& s = *s_;
  s.require_writable();
  const h5::QuietErrors quiet;
  s.guarded([&] { s.flush_now(); });
}

std::int64_t CharacterizationSessionWriter::frames() const {
  return s_->frames;
}
std::int64_t CharacterizationSessionWriter::frames_flushed() const {
  return s_->frames_flushed;
}
const std::string& CharacterizationSessionWriter::path() const {
  return s_->path;
}
bool CharacterizationSessionWriter::is_open() const {
  return !s_->closed;
}

void CharacterizationSessionWriter::finish(const dsp::TransferEstimate& t,
                                           const std::string& fit_json,
                                           const std::string& end_reason) {
  State& s = *s_;
  s.require_writable();
  const std::size_t B = t.frequency_hz.size();
  const auto bad = [&](const std::string& what) {
    throw Error(s.path + ": cannot store the characterization results: " + what);
  };
  if (B == 0) bad("no frequency bins");
  if (t.h_v_per_t.size() != B || t.asd_ratio_v_per_t.size() != B || t.coherence.size() != B ||
      t.asd_y_v_per_rthz.size() != B || t.asd_v_t_per_rthz.size() != B)
    bad("the spectra have unequal lengths");
  if (t.segments == 0) bad("no Welch segments");
  if (fit_json.empty()) bad("empty fit_json");
  const h5::QuietErrors quiet;
  try {
    s.guarded([&] {
      s.frequency.stage(t.frequency_hz.data(), B);
      s.asd_me.stage(t.asd_y_v_per_rthz.data(), B);
      s.asd_reference.stage(t.asd_v_t_per_rthz.data(), B);
      // std::complex<double> is layout-compatible with double[2] ([complex.numbers]).
      s.transfer.stage(t.h_v_per_t.data(), B);
      s.ratio.stage(t.asd_ratio_v_per_t.data(), B);
      s.coherence.stage(t.coherence.data(), B);
      s.fit_json.stage(fit_json.data(), fit_json.size());
      s.write_results_attrs(t.sample_rate_hz, t.bin_hz, static_cast<std::int64_t>(t.segments));
      s.flush_now();
    });
  } catch (...) {
    // Results that did not all reach the file are dropped (close rolls them
    // back); the samples flushed are kept.
    try {
      close(end_reason);
    } catch (...) {  // NOLINT(bugprone-empty-catch): the first error is the one to report
    }
    throw;
  }
  for (Column* c : s.result_columns()) c->mark_durable();
  s.results_stored = true;
  close(end_reason);
}

void CharacterizationSessionWriter::close(const std::string& end_reason) {
  State& s = *s_;
  if (s.closed) return;
  s.closed = true;
  const h5::QuietErrors quiet;
  std::string errors;
  const auto note = [&](const std::string& what) {
    if (!errors.empty()) errors += "; ";
    errors += what;
  };
  const auto attempt = [&](auto&& step) {
    try {
      step();
    } catch (const std::exception& e) {
      if (s.failure.empty()) s.failure = e.what();
      note(e.what());
    }
  };
  if (!s.failure.empty()) note("earlier write error: " + s.failure);
  if (s.failure.empty()) attempt([&] { s.flush_now(); });
  if (!s.failure.empty()) {
    // Back to the last complete flush, so that the file records no extent
    // whose chunks never reached the disk; results are all or nothing.
    bool rolled_back = s.raw.roll_back();
    for (Column* c : s.result_columns()) rolled_back = c->roll_back() && rolled_back;
    if (!rolled_back)
      note("shrinking to the flushed rows failed (HDF5: " + h5::take_error_stack().message + ")");
    if (!s.results_stored) attempt([&] { s.write_results_attrs(kNaN, kNaN, 0); });
  }
  attempt([&] {
    const hid_t root = s.file.get();
    h5::rewrite_fixed_string_attr(root, kAttrEndReason, s.end_reason_type.get(), kEndReasonBytes,
                                  end_reason, s.path);
    h5::rewrite_fixed_string_attr(root, kAttrClosedUtc, s.utc_type.get(), kUtcBytes,
                                  session::utc_now_iso8601(), s.path);
    const Handle attr =
        h5::own_attr(H5Aopen(root, kAttrFrames, H5P_DEFAULT), s.path, "attribute frames");
    const auto rows = static_cast<std::int64_t>(s.raw.rows_on_disk());
    h5::check_status(H5Awrite(attr.get(), H5T_NATIVE_INT64, &rows), s.path,
                     "writing attribute frames");
  });
  if (!s.close_handles())
    note("closing the file failed (HDF5: " + h5::take_error_stack().message + ")");
  if (errors.empty()) {
    // H5Fclose wrote the final superblock (status flag cleared); make it durable.
    const int fd = ::open(s.path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd >= 0) {
      (void)::fsync(fd);
      ::close(fd);
    }
    return;
  }
  throw Error(s.path + ": the characterization session was not completed: " + errors);
}

// ---- reader -------------------------------------------------------------

struct CharacterizationSessionReader::File {
  Handle file;
};

namespace {

using h5::damaged;
using h5::detail_of;
using h5::ForeignLayout;

const char* const kWriter = "a characterization session";

h5::StoredType stored_type_of(const std::string& name) {
  if (name == cs::kRawSamples) return {H5T_FLOAT, 4, "float32"};
  if (name == cs::kFitJson) return {H5T_INTEGER, 1, "uint8"};
  return {H5T_FLOAT, 8, "float64"};
}

Handle open_rows(hid_t file, const char* name, const std::vector<hsize_t>& row_dims,
                 const std::string& path, hsize_t* rows) {
  return h5::open_rows(file, name, row_dims, stored_type_of(name), kWriter, path, rows);
}

template <typename T>
std::vector<T> read_column(hid_t file, const char* name, const std::vector<hsize_t>& row_dims,
                           hid_t mem_type, hsize_t rows, const std::string& path) {
  hsize_t available = 0;
  const Handle ds = open_rows(file, name, row_dims, path, &available);
  if (available < rows) damaged(path, std::string(name) + " shrank while being read");
  hsize_t width = 1;
  for (const hsize_t d : row_dims) width *= d;
  std::vector<T> out(static_cast<std::size_t>(rows * width));
  h5::read_rows(ds.get(), 0, rows, row_dims, mem_type, out.data(), path, name);
  return out;
}

}  // namespace

CharacterizationSessionReader::~CharacterizationSessionReader() = default;

CharacterizationSessionReader::CharacterizationSessionReader(const std::string& path)
    : path_(path), file_(std::make_unique<File>()) {
  file_->file = h5::open_for_reading(path, "a metrack characterization session", &recovered_);
  const h5::QuietErrors quiet;
  const hid_t f = file_->file.get();

  std::optional<std::string> format;
  try {
    format = h5::read_string_attr(f, kAttrFormat, path);
  } catch (const Error& e) {
    damaged(path, "cannot read its format attribute: " + detail_of(path, e));
  }
  if (!format)
    throw Error(path + ": not a metrack characterization session (format attribute missing)");
  if (format->rfind("metrack-session/", 0) == 0)
    throw Error(path + ": an acquisition session (" + *format +
                "), not a characterization session (" + kCharacterizationSessionFormat + ")");
  if (format->rfind(kCharacterizationSessionFormatPrefix, 0) != 0)
    throw Error(path + ": not a metrack characterization session (format is \"" + *format + "\")");
  if (*format != kCharacterizationSessionFormat)
    throw Error(path + ": unsupported characterization session format \"" + *format +
                "\" (this metrack reads " + kCharacterizationSessionFormat + ")");

  try {
    const auto str = [&](const char* name) {
      return h5::read_string_attr(f, name, path).value_or("");
    };
    software_version_ = str(kAttrSoftwareVersion);
    created_utc_ = str(kAttrCreatedUtc);
    end_reason_ = str(kAttrEndReason);
    closed_utc_ = str(kAttrClosedUtc);

    // The setup: /setup_json is what the writer meant; the root attributes
    // must say the same (they are what HDFView shows).
    const std::string text = h5::read_string_dataset(f, cs::kSetupJson, path);
    json doc;
    try {
      doc = parse_json_text(text, path + ": /setup_json");
    } catch (const json::exception& e) {
      throw Error(path + ": /setup_json is not JSON (" + json_library_words(e.what()) + ")");
    }
    if (!doc.is_object()) throw Error(path + ": /setup_json is not a JSON object");
    for (const auto& fld : kNumbers) {
      const auto it = doc.find(fld.key);
      if (it == doc.end()) throw Error(path + ": /setup_json: " + fld.key + " missing");
      if (!it->is_number())
        throw Error(path + ": /setup_json: " + fld.key + " is " +
                    (it->is_null() ? std::string("null (NaN when written?)") : it->dump()) +
                    ", expected a number");
      const double v = it->get<double>();
      const double a = h5::read_double_attr(f, fld.key, path);
      if (std::isnan(a)) throw Error(path + ": attribute " + fld.key + " is NaN");
      if (a != v)
        throw Error(path + ": attribute " + fld.key + " (" + std::to_string(a) +
                    ") disagrees with /setup_json (" + std::to_string(v) + ")");
      setup_.*fld.member = v;
    }
    for (const auto& fld : kTexts) {
      const auto it = doc.find(fld.key);
      if (it == doc.end() || !it->is_string())
        throw Error(path + ": /setup_json: " + fld.key + " missing or not a string");
      setup_.*fld.member = it->get<std::string>();
      if (str(fld.key) != setup_.*fld.member)
        throw Error(path + ": attribute " + fld.key + " disagrees with /setup_json");
    }
    if (const auto it = doc.find(kCoilsDriven); it != doc.end()) {
      if (!it->is_boolean()) throw Error(path + ": /setup_json: coils_driven is not true or false");
      setup_.coils_driven = it->get<bool>();
    }
    if (const auto it = doc.find(kCarriers); it != doc.end()) {
      if (!it->is_array()) throw Error(path + ": /setup_json: carriers_hz is not a list");
      for (const auto& c : *it) {
        if (!c.is_number()) throw Error(path + ": /setup_json: carriers_hz holds a non-number");
        setup_.carriers_hz.push_back(c.get<double>());
      }
    }
    if (const std::string problem = setup_problem(setup_); !problem.empty())
      throw Error(path + ": /setup_json: " + problem);

    hsize_t rows = 0;
    open_rows(f, cs::kRawSamples, {kChannels}, path, &rows);
    frames_ = static_cast<std::int64_t>(rows);
    const std::int64_t frames_attr = h5::read_int_attr(f, kAttrFrames, path);
    const bool closed = !recovered_ && !end_reason_.empty();
    // -1 until the writer closes the file, then the rows it wrote.
    if ((closed || frames_attr != -1) && frames_attr != frames_)
      throw Error(path + ": /raw/samples has " + std::to_string(frames_) +
                  " frames, but the root attribute frames says " + std::to_string(frames_attr));

    // Results: every dataset the same length B, or all empty. A writer killed
    // while storing them may leave them partly written: then the file has no
    // results; in a file closed cleanly that is damage.
    hsize_t bins = 0;
    bool first = true, unequal = false;
    const char* unequal_name = "";
    for (const char* name : kTransferNames) {
      hsize_t n = 0;
      const bool pairs = std::string(name) == cs::kTransfer;  // (re, im)
      open_rows(f, name, pairs ? std::vector<hsize_t>{2} : std::vector<hsize_t>{}, path, &n);
      if (first) bins = n;
      if (n != bins && !unequal) {
        unequal = true;
        unequal_name = name;
      }
      first = false;
    }
    hsize_t fit_bytes = 0;
    open_rows(f, cs::kFitJson, {}, path, &fit_bytes);
    const Handle results =
        h5::own_group(H5Gopen2(f, cs::kResultsGroup, H5P_DEFAULT), path, "opening /results");
    const std::int64_t segments = h5::read_int_attr(results.get(), kAttrSegments, path);
    const bool any = bins > 0 || fit_bytes > 0 || segments > 0;
    const bool complete = !unequal && bins > 0 && fit_bytes > 0 && segments > 0;
    if (any && !complete) {
      if (closed) {
        throw Error(path + ": the results are incomplete (" +
                    (unequal
                         ? std::string(unequal_name) + " differs in length from " + cs::kFrequency
                     : bins == 0      ? std::string(cs::kFrequency) + " is empty"
                     : fit_bytes == 0 ? std::string(cs::kFitJson) + " is empty"
                                      : std::string("/results attribute segments is 0")) +
                    ")");
      }
    } else if (complete) {
      const double rate = h5::read_double_attr(results.get(), kAttrSampleRate, path);
      const double bin = h5::read_double_attr(results.get(), kAttrBin, path);
      if (rate != setup_.sample_rate_hz)
        throw Error(path + ": /results attribute sample_rate_hz (" + std::to_string(rate) +
                    ") is not the setup's (" + std::to_string(setup_.sample_rate_hz) + ")");
      if (!(bin > 0.0) || !std::isfinite(bin))
        throw Error(path + ": /results attribute bin_hz is not a positive number");
      // One segment of n = 2 (B - 1) or 2 B - 1 samples gives B bins: results
      // from more samples than the file holds were not made from them.
      if (static_cast<double>(frames_) < 2.0 * static_cast<double>(bins - 1))
        throw Error(path + ": " + cs::kFrequency + " has " + std::to_string(bins) +
                    " bins, more than " + std::to_string(frames_) +
                    " frames of /raw/samples can give");
      bins_ = static_cast<std::int64_t>(bins);
      fit_bytes_ = static_cast<std::int64_t>(fit_bytes);
      has_results_ = true;
    }
  } catch (const ForeignLayout&) {
    throw;
  } catch (const Error& e) {
    damaged(path, detail_of(path, e));
  }
}

std::int64_t CharacterizationSessionReader::read_raw(std::int64_t first_frame, std::int64_t frames,
                                                     float* interleaved) const {
  if (first_frame < 0 || frames < 0) throw Error(path_ + ": read_raw: negative position or count");
  const std::int64_t n = std::clamp<std::int64_t>(frames_ - first_frame, 0, frames);
  if (n == 0) return 0;
  const h5::QuietErrors quiet;
  try {
    hsize_t rows = 0;
    const Handle ds = open_rows(file_->file.get(), cs::kRawSamples, {kChannels}, path_, &rows);
    h5::read_rows(ds.get(), static_cast<hsize_t>(first_frame), static_cast<hsize_t>(n), {kChannels},
                  H5T_NATIVE_FLOAT, interleaved, path_, cs::kRawSamples);
  } catch (const Error& e) {
    damaged(path_, detail_of(path_, e));
  }
  return n;
}

CharacterizationSessionData CharacterizationSessionReader::read_all() const {
  CharacterizationSessionData d;
  d.setup = setup_;
  d.frames = frames_;
  d.end_reason = end_reason_;
  d.has_results = has_results_;
  if (!has_results_) return d;
  const h5::QuietErrors quiet;
  const hid_t f = file_->file.get();
  const auto B = static_cast<hsize_t>(bins_);
  try {
    auto& t = d.transfer;
    const Handle results =
        h5::own_group(H5Gopen2(f, cs::kResultsGroup, H5P_DEFAULT), path_, "opening /results");
    t.sample_rate_hz = h5::read_double_attr(results.get(), kAttrSampleRate, path_);
    t.bin_hz = h5::read_double_attr(results.get(), kAttrBin, path_);
    t.segments = static_cast<std::size_t>(h5::read_int_attr(results.get(), kAttrSegments, path_));
    t.frequency_hz = read_column<double>(f, cs::kFrequency, {}, H5T_NATIVE_DOUBLE, B, path_);
    t.asd_y_v_per_rthz = read_column<double>(f, cs::kAsdMe, {}, H5T_NATIVE_DOUBLE, B, path_);
    t.asd_v_t_per_rthz = read_column<double>(f, cs::kAsdReference, {}, H5T_NATIVE_DOUBLE, B, path_);
    t.asd_ratio_v_per_t = read_column<double>(f, cs::kAsdRatio, {}, H5T_NATIVE_DOUBLE, B, path_);
    t.coherence = read_column<double>(f, cs::kCoherence, {}, H5T_NATIVE_DOUBLE, B, path_);
    const auto h = read_column<double>(f, cs::kTransfer, {2}, H5T_NATIVE_DOUBLE, B, path_);
    t.h_v_per_t.resize(static_cast<std::size_t>(B));
    for (std::size_t i = 0; i < t.h_v_per_t.size(); ++i) t.h_v_per_t[i] = {h[2 * i], h[2 * i + 1]};
    const auto bytes = read_column<std::uint8_t>(f, cs::kFitJson, {}, H5T_NATIVE_UINT8,
                                                 static_cast<hsize_t>(fit_bytes_), path_);
    d.fit_json.assign(bytes.begin(), bytes.end());
  } catch (const Error& e) {
    damaged(path_, detail_of(path_, e));
  }
  if (!json::accept(d.fit_json)) damaged(path_, std::string(cs::kFitJson) + " is not JSON");
  return d;
}

bool is_characterization_session(const std::string& path) {
  try {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) return false;
    bool recovered = false;
    const Handle file =
        h5::open_for_reading(path, "a metrack characterization session", &recovered);
    const h5::QuietErrors quiet;
    const auto format = h5::read_string_attr(file.get(), kAttrFormat, path);
    return format && format->rfind(kCharacterizationSessionFormatPrefix, 0) == 0;
  } catch (const std::exception&) {
    return false;
  }
}

}  // namespace metrack::io
