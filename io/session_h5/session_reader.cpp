#include "io/session_h5/session_reader.h"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>

#include "core/error.h"
#include "io/session_h5/h5_util.h"
#include "io/session_h5/session_format.h"

namespace metrack::io {

using h5::Handle;

struct SessionReader::File {
  Handle file;
};

namespace {

// Attempts at reading a piece of metadata whose checksum fails, in SWMR read
// mode (HDF5's default there is 100, to ride out a writer's concurrent
// update). A damaged file must fail fast: a flipped bit once kept H5Fopen
// busy for over two minutes.
constexpr unsigned kSwmrReadAttempts = 10;

// HDF5's own metadata checksum (Jenkins lookup3), exported by libhdf5 since
// 1.8.7 though declared only in its private headers.
extern "C" std::uint32_t H5_checksum_metadata(const void* data, std::size_t len,
                                              std::uint32_t initval);

// Checks the superblock (HDF5 file format, version 2 and 3: signature,
// version, sizes, addresses, lookup3 checksum over the first 44 bytes) before
// HDF5 sees the file, so a damaged one is refused at once with a clear reason.
// Files with a user block or an older superblock are left to HDF5.
void check_superblock(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  unsigned char b[48] = {};
  if (!in.read(reinterpret_cast<char*>(b), sizeof b)) return;  // HDF5 will say what is wrong
  static const unsigned char kSignature[8] = {0x89, 'H', 'D', 'F', '\r', '\n', 0x1a, '\n'};
  if (std::memcmp(b, kSignature, 8) != 0) return;
  const unsigned version = b[8];
  if (version < 2) return;
  if (version > 3 || b[9] != 8 || b[10] != 8)
    throw Error(path + ": truncated or damaged (superblock version " + std::to_string(version) +
                " with " + std::to_string(b[9]) + "-byte addresses: not a file HDF5 1.10 writes)");
  std::uint32_t stored = 0;
  for (int k = 0; k < 4; ++k) stored |= static_cast<std::uint32_t>(b[44 + k]) << (8 * k);
  if (H5_checksum_metadata(b, 44, 0) != stored)
    throw Error(path + ": truncated or damaged (the HDF5 superblock's checksum does not match)");
}

// HDF5's global heap (where variable-length strings live: the format, pair
// names, metadata, rig and calibration JSON) has no checksum, and libhdf5
// 1.10 copies a heap object by the size the heap states: one flipped bit in a
// size crashed the reader (memcpy in H5HG_read). Every metrack writer creates
// its strings when the file is created, before any sample, so the heap
// collections sit near the start of the file: they are checked here, before
// HDF5 reads them. A collection (format: "GCOL", version 1, 3 zero bytes,
// 8-byte size, then objects of 2-byte index, 2-byte reference count, 4
// reserved bytes, 8-byte size and the data padded to 8 bytes; index 0 is the
// free space, whose size covers the rest) must be tiled exactly by its objects.
constexpr std::size_t kGlobalHeapScanBytes = std::size_t{4} << 20;
constexpr std::uint64_t kGlobalHeapMinSize = 4096;  // HDF5's H5HG_MINSIZE

std::uint64_t le(const unsigned char* p, int bytes) {
  std::uint64_t v = 0;
  for (int k = bytes - 1; k >= 0; --k) v = (v << 8) | p[k];
  return v;
}

void check_global_heaps(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::vector<unsigned char> b(kGlobalHeapScanBytes);
  in.read(reinterpret_cast<char*>(b.data()), static_cast<std::streamsize>(b.size()));
  b.resize(static_cast<std::size_t>(in.gcount()));
  std::error_code ec;
  const std::uint64_t file_size = std::filesystem::file_size(path, ec);
  if (ec) return;
  for (std::size_t at = 0; at + 16 <= b.size(); ++at) {
    if (b[at] != 'G' || std::memcmp(&b[at], "GCOL", 4) != 0) continue;
    if (b[at + 4] != 1 || b[at + 5] != 0 || b[at + 6] != 0 || b[at + 7] != 0) continue;
    const std::uint64_t size = le(&b[at + 8], 8);
    const auto bad = [&](const std::string& why) {
      throw Error(path + ": truncated or damaged (the global heap collection at byte " +
                  std::to_string(at) + " " + why + ")");
    };
    if (size < kGlobalHeapMinSize || size > file_size - at) bad("has an impossible size");
    if (at + size > b.size()) continue;  // beyond the part read: left to HDF5
    std::uint64_t p = 16;
    std::vector<bool> seen;
    while (size - p >= 16) {
      const unsigned char* o = &b[at + p];
      const std::uint64_t index = le(o, 2), bytes = le(o + 8, 8);
      if (index == 0) {
        if (bytes != size - p) bad("has a free space that does not end it");
        p = size;
        break;
      }
      if (index >= seen.size()) seen.resize(index + 1, false);
      if (seen[index]) bad("names object " + std::to_string(index) + " twice");
      seen[index] = true;
      const std::uint64_t need = 16 + (bytes + 7) / 8 * 8;
      if (bytes > size || need > size - p) bad("has an object larger than the collection");
      p += need;
    }
  }
}

// Rows are read in blocks so that read_all() needs little memory beyond its
// result, even for an hour-long session.
constexpr hsize_t kReadBlockRows = 4096;

// "truncated or damaged" wraps every HDF5 failure after the file opened: in a
// session that passed the format check, a failed read means damage.
[[noreturn]] void damaged(const std::string& path, const std::string& detail) {
  throw Error(path + ": truncated or damaged (" + detail + ")");
}

// Strips "path: " from an Error raised by the h5 helpers, to reword it.
std::string detail_of(const std::string& path, const std::exception& e) {
  std::string msg = e.what();
  const std::string prefix = path + ": ";
  if (msg.rfind(prefix, 0) == 0) msg.erase(0, prefix.size());
  return msg;
}

// Shape of a dataset: dims; throws "damaged" if it cannot be read.
std::vector<hsize_t> dims_of(hid_t ds, const std::string& path, const char* name) {
  const Handle space = h5::own_space(H5Dget_space(ds), path, std::string("reading ") + name);
  const int rank = H5Sget_simple_extent_ndims(space.get());
  if (rank < 0) damaged(path, std::string("cannot read the shape of ") + name);
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
  H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
  return dims;
}

std::string shape_text(const std::vector<hsize_t>& dims) {
  std::string s = "[";
  for (std::size_t i = 0; i < dims.size(); ++i) {
    if (i > 0) s += ", ";
    s += std::to_string(dims[i]);
  }
  return s + "]";
}

// A file whose layout metrack did not write: said as it is, not as "damaged".
class ForeignLayout : public Error {
 public:
  using Error::Error;
};

// The type every dataset of the layout is stored as (docs/session-format.md). HDF5 would
// convert an int32 or bool dataset to float silently; a session whose
// datasets have other types was not written by metrack and is refused.
struct StoredType {
  H5T_class_t cls;
  std::size_t bytes;
  const char* text;
};
StoredType stored_type_of(const char* name) {
  const std::string n = name;
  if (n == session::kEndSample) return {H5T_INTEGER, 8, "int64"};
  if (n == session::kReason) return {H5T_INTEGER, 1, "uint8"};
  if (n == session::kEventLabel)
    return {H5T_STRING, session::kEventLabelBytes, "a 128-byte string"};
  if (n == session::kRawSamples) return {H5T_FLOAT, 4, "float32"};
  return {H5T_FLOAT, 8, "float64"};
}

std::string describe_type(hid_t type) {
  const H5T_class_t cls = H5Tget_class(type);
  const std::size_t bytes = H5Tget_size(type);
  switch (cls) {
    case H5T_INTEGER:
      return (H5Tget_sign(type) == H5T_SGN_NONE ? "uint" : "int") + std::to_string(8 * bytes);
    case H5T_FLOAT:
      return "float" + std::to_string(8 * bytes);
    case H5T_STRING:
      return "a " + std::to_string(bytes) + "-byte string";
    case H5T_ENUM:
      return "an enum (e.g. bool)";
    case H5T_COMPOUND:
      return "a compound type";
    default:
      return "type class " + std::to_string(static_cast<int>(cls));
  }
}

// Opens `name`, checks its stored type and that its dims after the first are
// `row_dims`.
Handle open_rows(hid_t file, const char* name, const std::vector<hsize_t>& row_dims,
                 const std::string& path, hsize_t* rows) {
  Handle ds =
      h5::own_dataset(H5Dopen2(file, name, H5P_DEFAULT), path, std::string("opening ") + name);
  {
    const Handle type = h5::own_type(H5Dget_type(ds.get()), path, std::string("reading ") + name);
    const StoredType want = stored_type_of(name);
    if (H5Tget_class(type.get()) != want.cls || H5Tget_size(type.get()) != want.bytes)
      throw ForeignLayout(path + ": " + name + " is stored as " + describe_type(type.get()) +
                          ", a metrack session stores " + want.text +
                          " (a file not written by metrack?)");
  }
  const auto dims = dims_of(ds.get(), path, name);
  std::vector<hsize_t> want{0};
  want.insert(want.end(), row_dims.begin(), row_dims.end());
  if (dims.size() != want.size() || !std::equal(dims.begin() + 1, dims.end(), want.begin() + 1)) {
    want[0] = dims.empty() ? 0 : dims[0];
    throw Error(path + ": " + name + " has shape " + shape_text(dims) + ", the layout needs " +
                shape_text(want));
  }
  *rows = dims[0];
  return ds;
}

// Reads rows [first, first + count) of a dataset opened by open_rows.
void read_rows(hid_t ds, hsize_t first, hsize_t count, const std::vector<hsize_t>& row_dims,
               hid_t mem_type, void* out, const std::string& path, const char* name) {
  if (count == 0) return;
  const std::string what = std::string("reading ") + name;
  std::vector<hsize_t> offset{first}, cnt{count};
  for (const hsize_t d : row_dims) {
    offset.push_back(0);
    cnt.push_back(d);
  }
  const Handle file_space = h5::own_space(H5Dget_space(ds), path, what);
  h5::check_status(H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, offset.data(), nullptr,
                                       cnt.data(), nullptr),
                   path, what);
  const Handle mem_space = h5::own_space(
      H5Screate_simple(static_cast<int>(cnt.size()), cnt.data(), nullptr), path, what);
  h5::check_status(H5Dread(ds, mem_type, mem_space.get(), file_space.get(), H5P_DEFAULT, out), path,
                   what);
}

// Reads `rows` frame-major rows of `width` values in blocks; `sink(frame,
// row)` receives each row.
template <typename T, typename Sink>
void read_frame_major(hid_t file, const char* name, const std::vector<hsize_t>& row_dims,
                      hid_t mem_type, hsize_t rows, const std::string& path, Sink&& sink) {
  hsize_t available = 0;
  const Handle ds = open_rows(file, name, row_dims, path, &available);
  hsize_t width = 1;
  for (const hsize_t d : row_dims) width *= d;
  std::vector<T> block(static_cast<std::size_t>(std::min(rows, kReadBlockRows) * width));
  for (hsize_t first = 0; first < rows; first += kReadBlockRows) {
    const hsize_t n = std::min(kReadBlockRows, rows - first);
    read_rows(ds.get(), first, n, row_dims, mem_type, block.data(), path, name);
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

}  // namespace

SessionReader::SessionReader(SessionReader&&) noexcept = default;
SessionReader& SessionReader::operator=(SessionReader&&) noexcept = default;
SessionReader::~SessionReader() = default;

SessionReader::SessionReader(const std::string& path)
    : path_(path), file_(std::make_unique<File>()) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw Error(path + ": no such file");
  if (!std::filesystem::is_regular_file(path, ec)) throw Error(path + ": not a regular file");

  check_superblock(path);
  check_global_heaps(path);
  const h5::QuietErrors quiet;
  const htri_t is_hdf5 = H5Fis_hdf5(path.c_str());
  if (is_hdf5 == 0) throw Error(path + ": not an HDF5 file, so not a metrack session");
  if (is_hdf5 < 0) {
    throw Error(path + ": cannot read the file (HDF5: " + h5::take_error_stack().message + ")");
  }

  // As the writer: lock where possible, read anyway where locks are unsupported.
  const Handle fapl = h5::own_plist(H5Pcreate(H5P_FILE_ACCESS), path, "file access");
  h5::check_status(H5Pset_file_locking(fapl.get(), true, true), path, "file access");
  hid_t id = H5Fopen(path.c_str(), H5F_ACC_RDONLY, fapl.get());
  if (id < 0) {
    const h5::ErrorStack first = h5::take_error_stack();
    // A plain open checks the end of file against the stored end of
    // allocation; an SWMR open skips that check, so a truncated file must be
    // recognized here, before falling back.
    if (first.has(H5E_TRUNCATED)) {
      damaged(path, "the file is shorter than HDF5 recorded: " + first.message);
    }
    // The status flag of a file whose writer never closed it: SWMR read
    // ignores it (and writes nothing), and only needs the latest format.
    h5::check_status(H5Pset_metadata_read_attempts(fapl.get(), kSwmrReadAttempts), path,
                     "file access");
    id = H5Fopen(path.c_str(), H5F_ACC_RDONLY | H5F_ACC_SWMR_READ, fapl.get());
    if (id < 0) {
      const h5::ErrorStack second = h5::take_error_stack();
      damaged(path, "cannot open it: " + first.message + "; in SWMR read mode: " + second.message);
    }
    recovered_ = true;
  }
  file_->file = Handle(id, H5Fclose);
  const hid_t f = id;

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
    layout_.sample_rate_hz = h5::read_double_attr(f, session::kAttrSampleRate, path);
    layout_.frame_size = static_cast<int>(h5::read_int_attr(f, session::kAttrFrameSize, path));
    layout_.input_channels =
        static_cast<int>(h5::read_int_attr(f, session::kAttrInputChannels, path));
    layout_.coils = static_cast<int>(h5::read_int_attr(f, session::kAttrCoilCount, path));
    layout_.pair_names = h5::read_string_array_attr(f, session::kAttrPairNames, path);
    layout_.raw = h5::link_exists(f, session::kRawSamples);
    layout_.rig_json = h5::read_string_dataset(f, session::kRigJson, path);
    if (h5::link_exists(f, session::kCalibrationJson))
      layout_.calibration_json = h5::read_string_dataset(f, session::kCalibrationJson, path);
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
