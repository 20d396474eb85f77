#include "io/session_h5/h5_util.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <system_error>

#include "core/error.h"

namespace metrack::io::h5 {

Handle& Handle::operator=(Handle&& other) noexcept {
  if (this != &other) {
    (void)close();
    id_ = other.id_;
    closer_ = other.closer_;
    other.id_ = H5I_INVALID_HID;
  }
  return *this;
}

herr_t Handle::close() noexcept {
  if (id_ < 0 || closer_ == nullptr) return 0;
  const herr_t status = closer_(id_);
  id_ = H5I_INVALID_HID;
  return status;
}

QuietErrors::QuietErrors() {
  // Before the library's first use: no clean-up at exit. After a failed open
  // HDF5 keeps internal objects it cannot release, and its exit handler then
  // prints "HDF5: infinite loop closing library" after metrack's own message.
  // Every file metrack writes is closed explicitly, so there is nothing left
  // for the handler to flush.
  static const bool no_atexit = (H5dont_atexit(), true);
  (void)no_atexit;
  H5Eget_auto2(H5E_DEFAULT, &func_, &data_);
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
}

QuietErrors::~QuietErrors() {
  H5Eset_auto2(H5E_DEFAULT, func_, data_);
}

bool ErrorStack::has(hid_t minor) const {
  return std::find(minors.begin(), minors.end(), minor) != minors.end();
}

namespace {

struct WalkState {
  std::vector<std::string> descriptions;
  std::vector<hid_t> minors;
};

herr_t walk_entry(unsigned /*n*/, const H5E_error2_t* err, void* client) {
  auto* state = static_cast<WalkState*>(client);
  state->descriptions.emplace_back(err->desc != nullptr && *err->desc != '\0' ? err->desc
                                                                              : err->func_name);
  state->minors.push_back(err->min_num);
  return 0;
}

}  // namespace

ErrorStack take_error_stack() {
  WalkState state;
  // Upward: from where the error was detected out to the API call.
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, walk_entry, &state);
  H5Eclear2(H5E_DEFAULT);
  // Some descriptions embed ctime() output, which ends in a newline.
  for (auto& d : state.descriptions) std::replace(d.begin(), d.end(), '\n', ' ');
  ErrorStack stack;
  stack.minors = std::move(state.minors);
  if (state.descriptions.empty()) {
    stack.message = "no details";
  } else if (state.descriptions.size() == 1) {
    stack.message = state.descriptions.front();
  } else {
    stack.message = state.descriptions.back() + ": " + state.descriptions.front();
  }
  return stack;
}

void fail(const std::string& file, const std::string& what) {
  throw Error(file + ": " + what + " (HDF5: " + take_error_stack().message + ")");
}

hid_t check(hid_t id, const std::string& file, const std::string& what) {
  if (id < 0) fail(file, what);
  return id;
}

void check_status(herr_t status, const std::string& file, const std::string& what) {
  if (status < 0) fail(file, what);
}

Handle own_file(hid_t id, const std::string& file, const std::string& what) {
  return Handle(check(id, file, what), H5Fclose);
}
Handle own_group(hid_t id, const std::string& file, const std::string& what) {
  return Handle(check(id, file, what), H5Gclose);
}
Handle own_dataset(hid_t id, const std::string& file, const std::string& what) {
  return Handle(check(id, file, what), H5Dclose);
}
Handle own_space(hid_t id, const std::string& file, const std::string& what) {
  return Handle(check(id, file, what), H5Sclose);
}
Handle own_type(hid_t id, const std::string& file, const std::string& what) {
  return Handle(check(id, file, what), H5Tclose);
}
Handle own_attr(hid_t id, const std::string& file, const std::string& what) {
  return Handle(check(id, file, what), H5Aclose);
}
Handle own_plist(hid_t id, const std::string& file, const std::string& what) {
  return Handle(check(id, file, what), H5Pclose);
}

Handle vl_string_type(const std::string& file) {
  Handle type = own_type(H5Tcopy(H5T_C_S1), file, "string type");
  check_status(H5Tset_size(type.get(), H5T_VARIABLE), file, "string type");
  check_status(H5Tset_cset(type.get(), H5T_CSET_UTF8), file, "string type");
  return type;
}

Handle fixed_string_type(std::size_t bytes, const std::string& file) {
  Handle type = own_type(H5Tcopy(H5T_C_S1), file, "string type");
  check_status(H5Tset_size(type.get(), bytes), file, "string type");
  // NULLTERM: h5dump then prints "label", not "label\000\000...".
  check_status(H5Tset_strpad(type.get(), H5T_STR_NULLTERM), file, "string type");
  check_status(H5Tset_cset(type.get(), H5T_CSET_UTF8), file, "string type");
  return type;
}

namespace {

void write_attr_raw(hid_t obj, const char* name, hid_t file_type, hid_t mem_type, hid_t space,
                    const void* data, const std::string& file) {
  const std::string what = std::string("attribute ") + name;
  const Handle attr =
      own_attr(H5Acreate2(obj, name, file_type, space, H5P_DEFAULT, H5P_DEFAULT), file, what);
  check_status(H5Awrite(attr.get(), mem_type, data), file, what);
}

}  // namespace

void write_attr(hid_t obj, const char* name, const std::string& value, const std::string& file) {
  const Handle type = vl_string_type(file);
  const Handle space = own_space(H5Screate(H5S_SCALAR), file, "dataspace");
  const char* p = value.c_str();
  write_attr_raw(obj, name, type.get(), type.get(), space.get(), &p, file);
}

void write_attr(hid_t obj, const char* name, const std::vector<std::string>& value,
                const std::string& file) {
  const Handle type = vl_string_type(file);
  const hsize_t n = value.size();
  const Handle space = own_space(H5Screate_simple(1, &n, nullptr), file, "dataspace");
  std::vector<const char*> ptrs;
  ptrs.reserve(value.size());
  for (const auto& s : value) ptrs.push_back(s.c_str());
  write_attr_raw(obj, name, type.get(), type.get(), space.get(), ptrs.data(), file);
}

void write_attr(hid_t obj, const char* name, double value, const std::string& file) {
  const Handle space = own_space(H5Screate(H5S_SCALAR), file, "dataspace");
  write_attr_raw(obj, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, space.get(), &value, file);
}

void write_attr(hid_t obj, const char* name, std::int64_t value, const std::string& file) {
  const Handle space = own_space(H5Screate(H5S_SCALAR), file, "dataspace");
  write_attr_raw(obj, name, H5T_STD_I64LE, H5T_NATIVE_INT64, space.get(), &value, file);
}

bool has_attr(hid_t obj, const char* name) {
  return H5Aexists(obj, name) > 0;
}

namespace {
// As has_attr, but a failure to tell (a damaged object header) is an error,
// not "missing".
bool attr_exists(hid_t obj, const char* name, const std::string& file) {
  const htri_t r = H5Aexists(obj, name);
  if (r < 0) fail(file, std::string("checking for attribute ") + name);
  return r > 0;
}
}  // namespace

namespace {

// Reads n strings (variable- or fixed-length) from an attribute or dataset.
template <typename ReadFn>
std::vector<std::string> read_strings(hid_t stored_type, hid_t space, std::size_t n, ReadFn&& read,
                                      const std::string& file, const std::string& what) {
  if (H5Tget_class(stored_type) != H5T_STRING) throw Error(file + ": " + what + " is not a string");
  std::vector<std::string> out;
  out.reserve(n);
  // The memory type takes the stored character set: HDF5 has no conversion
  // between ASCII and UTF-8 (other tools write ASCII; we write UTF-8).
  const H5T_cset_t cset = H5Tget_cset(stored_type);
  if (H5Tis_variable_str(stored_type) > 0) {
    const Handle mem = vl_string_type(file);
    check_status(H5Tset_cset(mem.get(), cset), file, what);
    std::vector<char*> ptrs(n, nullptr);
    check_status(read(mem.get(), ptrs.data()), file, what);
    for (const char* p : ptrs) out.emplace_back(p != nullptr ? p : "");
    H5Dvlen_reclaim(mem.get(), space, H5P_DEFAULT, ptrs.data());
  } else {
    const std::size_t size = H5Tget_size(stored_type);
    const Handle mem = fixed_string_type(size, file);
    check_status(H5Tset_cset(mem.get(), cset), file, what);
    std::vector<char> buf(n * size);
    check_status(read(mem.get(), buf.data()), file, what);
    for (std::size_t i = 0; i < n; ++i) {
      const char* p = buf.data() + i * size;
      out.emplace_back(p, strnlen(p, size));
    }
  }
  return out;
}

std::size_t element_count(hid_t space) {
  const hssize_t n = H5Sget_simple_extent_npoints(space);
  return n < 0 ? 0 : static_cast<std::size_t>(n);
}

}  // namespace

std::optional<std::string> read_string_attr(hid_t obj, const char* name, const std::string& file) {
  if (!attr_exists(obj, name, file)) return std::nullopt;
  const std::string what = std::string("attribute ") + name;
  const Handle attr = own_attr(H5Aopen(obj, name, H5P_DEFAULT), file, what);
  const Handle type = own_type(H5Aget_type(attr.get()), file, what);
  const Handle space = own_space(H5Aget_space(attr.get()), file, what);
  if (element_count(space.get()) != 1) throw Error(file + ": " + what + " is not a single string");
  auto strings = read_strings(
      type.get(), space.get(), 1,
      [&](hid_t mem, void* buf) { return H5Aread(attr.get(), mem, buf); }, file, what);
  return strings.front();
}

std::vector<std::string> read_string_array_attr(hid_t obj, const char* name,
                                                const std::string& file) {
  const std::string what = std::string("attribute ") + name;
  if (!attr_exists(obj, name, file)) throw Error(file + ": " + what + " missing");
  const Handle attr = own_attr(H5Aopen(obj, name, H5P_DEFAULT), file, what);
  const Handle type = own_type(H5Aget_type(attr.get()), file, what);
  const Handle space = own_space(H5Aget_space(attr.get()), file, what);
  return read_strings(
      type.get(), space.get(), element_count(space.get()),
      [&](hid_t mem, void* buf) { return H5Aread(attr.get(), mem, buf); }, file, what);
}

namespace {

template <typename T>
T read_scalar_attr(hid_t obj, const char* name, hid_t mem_type, H5T_class_t expected,
                   const std::string& file) {
  const std::string what = std::string("attribute ") + name;
  if (!attr_exists(obj, name, file)) throw Error(file + ": " + what + " missing");
  const Handle attr = own_attr(H5Aopen(obj, name, H5P_DEFAULT), file, what);
  const Handle type = own_type(H5Aget_type(attr.get()), file, what);
  const Handle space = own_space(H5Aget_space(attr.get()), file, what);
  const H5T_class_t cls = H5Tget_class(type.get());
  if ((cls != H5T_INTEGER && cls != H5T_FLOAT) || (expected == H5T_INTEGER && cls != expected) ||
      element_count(space.get()) != 1) {
    throw Error(file + ": " + what + " is not a single number");
  }
  T value{};
  check_status(H5Aread(attr.get(), mem_type, &value), file, what);
  return value;
}

}  // namespace

double read_double_attr(hid_t obj, const char* name, const std::string& file) {
  return read_scalar_attr<double>(obj, name, H5T_NATIVE_DOUBLE, H5T_FLOAT, file);
}

std::int64_t read_int_attr(hid_t obj, const char* name, const std::string& file) {
  return read_scalar_attr<std::int64_t>(obj, name, H5T_NATIVE_INT64, H5T_INTEGER, file);
}

void write_string_dataset(hid_t loc, const char* name, const std::string& value,
                          const std::string& file) {
  const std::string what = std::string("dataset ") + name;
  const Handle type = vl_string_type(file);
  const Handle space = own_space(H5Screate(H5S_SCALAR), file, "dataspace");
  const Handle ds = own_dataset(
      H5Dcreate2(loc, name, type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), file,
      what);
  const char* p = value.c_str();
  check_status(H5Dwrite(ds.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, &p), file, what);
}

std::string read_string_dataset(hid_t loc, const char* name, const std::string& file) {
  const std::string what = std::string("dataset ") + name;
  const Handle ds = own_dataset(H5Dopen2(loc, name, H5P_DEFAULT), file, what);
  const Handle type = own_type(H5Dget_type(ds.get()), file, what);
  const Handle space = own_space(H5Dget_space(ds.get()), file, what);
  if (element_count(space.get()) != 1) throw Error(file + ": " + what + " is not a single string");
  // A variable-length string's length is stored beside its heap address in the
  // dataset's data block, which has no checksum: HDF5 allocates (and zeroes)
  // whatever length it finds before it looks for the heap object. A damaged
  // length claimed 1.8 GB and took 16 s (found by fuzzing). A string cannot be
  // longer than the file that holds it.
  if (H5Tis_variable_str(type.get()) > 0) {
    const haddr_t at = H5Dget_offset(ds.get());
    std::ifstream in(file, std::ios::binary);
    unsigned char b[4] = {};
    if (at != HADDR_UNDEF && in.seekg(static_cast<std::streamoff>(at)) &&
        in.read(reinterpret_cast<char*>(b), 4)) {
      const std::uint64_t length = b[0] | (b[1] << 8) | (b[2] << 16) | (std::uint64_t{b[3]} << 24);
      std::error_code ec;
      const std::uint64_t size = std::filesystem::file_size(file, ec);
      if (!ec && length > size)
        throw Error(file + ": " + what + " claims " + std::to_string(length) +
                    " bytes, more than the whole file");
    }
  }
  return read_strings(
             type.get(), space.get(), 1,
             [&](hid_t mem, void* buf) {
               return H5Dread(ds.get(), mem, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf);
             },
             file, what)
      .front();
}

bool link_exists(hid_t loc, const char* path) {
  // H5Lexists fails (rather than returning 0) when an intermediate group is
  // missing, so walk the path one component at a time.
  std::string prefix;
  std::string rest = path;
  if (!rest.empty() && rest.front() == '/') {
    prefix = "/";
    rest.erase(0, 1);
  }
  while (!rest.empty()) {
    const auto slash = rest.find('/');
    prefix += rest.substr(0, slash);
    if (H5Lexists(loc, prefix.c_str(), H5P_DEFAULT) <= 0) return false;
    if (slash == std::string::npos) break;
    prefix += '/';
    rest.erase(0, slash + 1);
  }
  return true;
}

// ---- writing ----------------------------------------------------------

namespace {
// 512 kB holds a session's object headers and the index blocks of the chunks
// being written. The cache fills during the first hour of a session and
// costs about twice its size in RSS (each entry keeps its on-disk image too),
// so a smaller cache keeps the recorder's memory flatter over a long session
// (docs/results/performance.md#recorder-memory-over-long-recordings).
constexpr std::size_t kMetadataCacheBytes = 512u << 10;
}  // namespace

Handle create_new_file(const std::string& path, const std::string& what,
                       const std::string& the_file) {
  std::error_code ec;
  const auto exists = [&] {
    if (std::filesystem::exists(std::filesystem::symlink_status(path, ec)))
      throw Error(path + ": file exists; " + what + " is never overwritten (choose a new name)");
  };
  exists();
  const Handle fapl = own_plist(H5Pcreate(H5P_FILE_ACCESS), path, "file access");
  // SWMR needs the latest file format (superblock v3, checksummed metadata).
  check_status(H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_LATEST, H5F_LIBVER_LATEST), path,
               "file access");
  // Lock where the file system can (never two writers), but record anyway on
  // one that cannot (NFS without flock), where HDF5 would otherwise refuse.
  check_status(H5Pset_file_locking(fapl.get(), true, true), path, "file access");
  // A fixed, small metadata cache. HDF5's default grows adaptively towards
  // 32 MB, and a long recording's chunk indices (one entry per 32 frames or
  // 0.1 s of raw samples, ~10^5 an hour) filled it: the recorder's RSS grew
  // ~3.5 MB per hour of audio. Entries are flushed every 0.5 s anyway, so a
  // small cache only evicts clean index blocks, which are rarely read again.
  {
    H5AC_cache_config_t mdc{};
    mdc.version = H5AC__CURR_CACHE_CONFIG_VERSION;
    check_status(H5Pget_mdc_config(fapl.get(), &mdc), path, "file access");
    mdc.set_initial_size = true;
    mdc.initial_size = kMetadataCacheBytes;
    mdc.min_size = kMetadataCacheBytes;
    mdc.max_size = kMetadataCacheBytes;
    mdc.incr_mode = H5C_incr__off;
    mdc.flash_incr_mode = H5C_flash_incr__off;
    mdc.decr_mode = H5C_decr__off;
    check_status(H5Pset_mdc_config(fapl.get(), &mdc), path, "file access");
  }
  // The chunk cache is bounded per column (Column::reopen), not here: on
  // this access list (H5Pset_cache) it would let chunks leave the cache
  // before a flush, which a full disk punishes (Column::flush_due).
  // H5F_ACC_EXCL (O_EXCL) closes the race between the check above and here.
  const hid_t id = H5Fcreate(path.c_str(), H5F_ACC_EXCL, H5P_DEFAULT, fapl.get());
  if (id < 0) {
    const auto stack = take_error_stack();
    exists();
    throw Error(path + ": cannot create " + the_file + " (HDF5: " + stack.message + ")");
  }
  return Handle(id, H5Fclose);
}

int file_descriptor(hid_t file) {
  int* fd = nullptr;
  if (H5Fget_vfd_handle(file, H5P_DEFAULT, reinterpret_cast<void**>(&fd)) >= 0 && fd != nullptr)
    return *fd;
  return -1;
}

namespace {
// Chunk cache per dataset: a bound, because HDF5's default (521 chunks or
// 1 MB per dataset) keeps ~3 minutes of a small column's chunks, and the
// recorder's RSS grew ~5 MB over a session's first minutes
// (packaging/soak-record.sh); and room for the chunks of one flush
// interval (0.5 s is 5 raw chunks), so that a chunk completed by two writes
// is compressed once, at the flush, and no chunk leaves the cache before it
// was flushed (see flush_due).
constexpr std::size_t kCacheChunks = 12;
constexpr std::size_t kCacheSlots = 23;  // a prime, as the HDF5 guide advises; > kCacheChunks
// Dirty chunks that make a flush due: a write touches at most 2 more chunks
// (a partial chunk and the next) and the flush 1, which leaves a margin.
constexpr std::size_t kFlushDueChunks = kCacheChunks / 2;

Handle column_access(std::size_t chunk_bytes, const std::string& path, const std::string& what) {
  Handle dapl = own_plist(H5Pcreate(H5P_DATASET_ACCESS), path, what);
  // w0 = 1: a fully written chunk is the first to go.
  check_status(H5Pset_chunk_cache(dapl.get(), kCacheSlots, kCacheChunks * chunk_bytes, 1.0), path,
               what);
  return dapl;
}
}  // namespace

Column::Column(hid_t file, const char* name, hid_t file_type, hid_t mem_type, std::size_t row_bytes,
               std::vector<hsize_t> row_dims, hsize_t chunk_rows, int deflate_level,
               const void* fill_value, const std::string& path)
    : name_(name),
      mem_type_(mem_type),
      row_bytes_(row_bytes),
      row_dims_(std::move(row_dims)),
      chunk_rows_(chunk_rows),
      compressed_(deflate_level > 0) {
  std::vector<hsize_t> dims{0}, max_dims{H5S_UNLIMITED}, chunk{chunk_rows};
  for (const hsize_t d : row_dims_) {
    dims.push_back(d);
    max_dims.push_back(d);
    chunk.push_back(d);
  }
  const int rank = static_cast<int>(dims.size());
  const std::string what = std::string("creating ") + name;
  const Handle space = own_space(H5Screate_simple(rank, dims.data(), max_dims.data()), path, what);
  const Handle dcpl = own_plist(H5Pcreate(H5P_DATASET_CREATE), path, what);
  check_status(H5Pset_chunk(dcpl.get(), rank, chunk.data()), path, what);
  // Shuffle groups the bytes of each value, which is what lets deflate
  // compress floats; fletcher32 makes a damaged chunk an error, not data.
  // Level 0 stores the chunks uncompressed (no shuffle either: it only helps
  // deflate).
  if (deflate_level > 0) {
    check_status(H5Pset_shuffle(dcpl.get()), path, what);
    check_status(H5Pset_deflate(dcpl.get(), static_cast<unsigned>(deflate_level)), path, what);
  }
  check_status(H5Pset_fletcher32(dcpl.get()), path, what);
  if (fill_value != nullptr) {
    check_status(H5Pset_fill_value(dcpl.get(), mem_type, fill_value), path, what);
  }
  const Handle dapl = column_access(chunk_rows * row_bytes, path, what);
  ds_ = own_dataset(
      H5Dcreate2(file, name, file_type, space.get(), H5P_DEFAULT, dcpl.get(), dapl.get()), path,
      what);
  std::string full(256, '\0');
  const ssize_t n = H5Iget_name(ds_.get(), full.data(), full.size());
  if (n <= 0 || static_cast<std::size_t>(n) >= full.size())
    throw Error(path + ": " + what + ": cannot read back its HDF5 path");
  full.resize(static_cast<std::size_t>(n));
  hdf5_path_ = std::move(full);
}

void Column::reopen(hid_t file, const std::string& path) {
  if (!ds_) return;
  const std::string what = "reopening " + hdf5_path_;
  const Handle dapl = column_access(chunk_rows_ * row_bytes_, path, what);
  // Nothing is written yet (SWMR has just started), so closing loses nothing;
  // this is the only handle, so the reopened dataset gets the new cache.
  check_status(ds_.close(), path, what);
  ds_ = own_dataset(H5Dopen2(file, hdf5_path_.c_str(), dapl.get()), path, what);
}

void Column::stage(const void* rows, std::size_t count) {
  const auto* p = static_cast<const unsigned char*>(rows);
  staged_.insert(staged_.end(), p, p + count * row_bytes_);
}

void Column::write_staged(const std::string& path, Tail tail) {
  hsize_t n = staged_rows();
  if (tail == Tail::kWholeChunks || (tail == Tail::kWholeChunksIfCompressed && compressed_)) {
    const hsize_t boundary = (rows_on_disk_ + n) / chunk_rows_ * chunk_rows_;
    n = boundary > rows_on_disk_ ? boundary - rows_on_disk_ : 0;
  }
  if (n == 0) return;
  const std::string what = std::string("writing ") + name_;
  std::vector<hsize_t> dims{rows_on_disk_ + n}, offset{rows_on_disk_}, count{n};
  for (const hsize_t d : row_dims_) {
    dims.push_back(d);
    offset.push_back(0);
    count.push_back(d);
  }
  check_status(H5Dset_extent(ds_.get(), dims.data()), path, what);
  const Handle file_space = own_space(H5Dget_space(ds_.get()), path, what);
  check_status(H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, offset.data(), nullptr,
                                   count.data(), nullptr),
               path, what);
  const Handle mem_space = own_space(
      H5Screate_simple(static_cast<int>(count.size()), count.data(), nullptr), path, what);
  check_status(H5Dwrite(ds_.get(), mem_type_, mem_space.get(), file_space.get(), H5P_DEFAULT,
                        staged_.data()),
               path, what);
  if (!first_dirty_chunk_) first_dirty_chunk_ = rows_on_disk_ / chunk_rows_;
  rows_on_disk_ += n;
  staged_.erase(staged_.begin(), staged_.begin() + static_cast<std::ptrdiff_t>(n * row_bytes_));
}

void Column::flush(const std::string& path) {
  check_status(H5Dflush(ds_.get()), path, std::string("flushing ") + name_);
  first_dirty_chunk_.reset();
}

bool Column::flush_due() const {
  if (!first_dirty_chunk_ || rows_on_disk_ == 0) return false;
  const hsize_t dirty = (rows_on_disk_ - 1) / chunk_rows_ - *first_dirty_chunk_ + 1;
  return dirty >= kFlushDueChunks;
}

bool Column::roll_back() {
  if (!ds_ || rows_on_disk_ == durable_rows_) return true;
  std::vector<hsize_t> dims{durable_rows_};
  dims.insert(dims.end(), row_dims_.begin(), row_dims_.end());
  staged_.clear();
  rows_on_disk_ = durable_rows_;
  return H5Dset_extent(ds_.get(), dims.data()) >= 0;
}

std::string utf8_prefix(const std::string& s, std::size_t max_bytes) {
  if (s.size() <= max_bytes) return s;
  std::size_t n = max_bytes;
  while (n > 0 && (static_cast<unsigned char>(s[n]) & 0xC0) == 0x80) --n;
  return s.substr(0, n);
}

void create_fixed_string_attr(hid_t obj, const char* name, hid_t type, std::size_t bytes,
                              const std::string& file) {
  const Handle space = own_space(H5Screate(H5S_SCALAR), file, "dataspace");
  const std::vector<char> zeros(bytes, '\0');
  const Handle attr = own_attr(H5Acreate2(obj, name, type, space.get(), H5P_DEFAULT, H5P_DEFAULT),
                               file, std::string("attribute ") + name);
  check_status(H5Awrite(attr.get(), type, zeros.data()), file, std::string("attribute ") + name);
}

void rewrite_fixed_string_attr(hid_t obj, const char* name, hid_t type, std::size_t bytes,
                               const std::string& value, const std::string& file) {
  std::vector<char> buf(bytes, '\0');
  const std::string v = utf8_prefix(value, bytes - 1);  // NUL-terminated
  std::copy(v.begin(), v.end(), buf.begin());
  const Handle attr =
      own_attr(H5Aopen(obj, name, H5P_DEFAULT), file, std::string("attribute ") + name);
  check_status(H5Awrite(attr.get(), type, buf.data()), file,
               std::string("writing attribute ") + name);
}

// ---- reading ----------------------------------------------------------

namespace {

// Attempts at reading a piece of metadata whose checksum fails, in SWMR read
// mode (HDF5's default there is 100, to ride out a writer's concurrent
// update). A damaged file must fail fast: a flipped bit once kept H5Fopen
// busy for over two minutes.
constexpr unsigned kSwmrReadAttempts = 10;

std::uint64_t le(const unsigned char* p, int bytes) {
  std::uint64_t v = 0;
  for (int k = bytes - 1; k >= 0; --k) v = (v << 8) | p[k];
  return v;
}

// HDF5's global heap (where variable-length strings live) has no checksum
// and libhdf5 1.10 copies a heap object by the size the heap states. Every
// metrack writer creates its strings when the file is created, before any
// sample, so the heap collections sit near the start of the file: they are
// checked here, before HDF5 reads them. A collection (format: "GCOL", version
// 1, 3 zero bytes, 8-byte size, then objects of 2-byte index, 2-byte
// reference count, 4 reserved bytes, 8-byte size and the data padded to 8
// bytes; index 0 is the free space, whose size covers the rest) must be
// tiled exactly by its objects.
constexpr std::size_t kGlobalHeapScanBytes = std::size_t{4} << 20;
constexpr std::uint64_t kGlobalHeapMinSize = 4096;  // HDF5's H5HG_MINSIZE

}  // namespace

// HDF5's own metadata checksum (Jenkins lookup3), exported by libhdf5 since
// 1.8.7 though declared only in its private headers.
extern "C" std::uint32_t H5_checksum_metadata(const void* data, std::size_t len,
                                              std::uint32_t initval);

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

Handle open_for_reading(const std::string& path, const std::string& noun, bool* recovered) {
  *recovered = false;
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw Error(path + ": no such file");
  if (!std::filesystem::is_regular_file(path, ec)) throw Error(path + ": not a regular file");

  check_superblock(path);
  check_global_heaps(path);
  const QuietErrors quiet;
  const htri_t is_hdf5 = H5Fis_hdf5(path.c_str());
  if (is_hdf5 == 0) throw Error(path + ": not an HDF5 file, so not " + noun);
  if (is_hdf5 < 0) {
    throw Error(path + ": cannot read the file (HDF5: " + take_error_stack().message + ")");
  }

  // As the writers: lock where possible, read anyway where locks are unsupported.
  const Handle fapl = own_plist(H5Pcreate(H5P_FILE_ACCESS), path, "file access");
  check_status(H5Pset_file_locking(fapl.get(), true, true), path, "file access");
  hid_t id = H5Fopen(path.c_str(), H5F_ACC_RDONLY, fapl.get());
  if (id < 0) {
    const ErrorStack first = take_error_stack();
    // A plain open checks the end of file against the stored end of
    // allocation; an SWMR open skips that check, so a truncated file must be
    // recognized here, before falling back.
    if (first.has(H5E_TRUNCATED)) {
      damaged(path, "the file is shorter than HDF5 recorded: " + first.message);
    }
    // The status flag of a file whose writer never closed it: SWMR read
    // ignores it (and writes nothing), and only needs the latest format.
    check_status(H5Pset_metadata_read_attempts(fapl.get(), kSwmrReadAttempts), path, "file access");
    id = H5Fopen(path.c_str(), H5F_ACC_RDONLY | H5F_ACC_SWMR_READ, fapl.get());
    if (id < 0) {
      const ErrorStack second = take_error_stack();
      damaged(path, "cannot open it: " + first.message + "; in SWMR read mode: " + second.message);
    }
    *recovered = true;
  }
  return Handle(id, H5Fclose);
}

void damaged(const std::string& path, const std::string& detail) {
  throw Error(path + ": truncated or damaged (" + detail + ")");
}

std::string detail_of(const std::string& path, const std::exception& e) {
  std::string msg = e.what();
  const std::string prefix = path + ": ";
  if (msg.rfind(prefix, 0) == 0) msg.erase(0, prefix.size());
  return msg;
}

std::vector<hsize_t> dims_of(hid_t ds, const std::string& path, const char* name) {
  const Handle space = own_space(H5Dget_space(ds), path, std::string("reading ") + name);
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

Handle open_rows(hid_t file, const char* name, const std::vector<hsize_t>& row_dims,
                 const StoredType& want, const std::string& writer, const std::string& path,
                 hsize_t* rows) {
  Handle ds = own_dataset(H5Dopen2(file, name, H5P_DEFAULT), path, std::string("opening ") + name);
  {
    const Handle type = own_type(H5Dget_type(ds.get()), path, std::string("reading ") + name);
    if (H5Tget_class(type.get()) != want.cls || H5Tget_size(type.get()) != want.bytes)
      throw ForeignLayout(path + ": " + name + " is stored as " + describe_type(type.get()) + ", " +
                          writer + " stores " + want.text + " (a file not written by metrack?)");
  }
  const auto dims = dims_of(ds.get(), path, name);
  std::vector<hsize_t> expected{0};
  expected.insert(expected.end(), row_dims.begin(), row_dims.end());
  if (dims.size() != expected.size() ||
      !std::equal(dims.begin() + 1, dims.end(), expected.begin() + 1)) {
    expected[0] = dims.empty() ? 0 : dims[0];
    throw Error(path + ": " + name + " has shape " + shape_text(dims) + ", the layout needs " +
                shape_text(expected));
  }
  check_rows_stored(ds.get(), dims, path, name);
  *rows = dims[0];
  return ds;
}

void check_rows_stored(hid_t ds, const std::vector<hsize_t>& dims, const std::string& path,
                       const char* name) {
  if (dims.empty() || dims[0] == 0) return;
  const std::string what = std::string("reading the storage of ") + name;
  long double elements = 1;
  for (const hsize_t d : dims) elements *= static_cast<long double>(d);
  if (elements == 0) return;
  const Handle dcpl = own_plist(H5Dget_create_plist(ds), path, what);
  const auto refuse = [&](const std::string& holds) {
    throw Error(path + ": " + name + " declares " + std::to_string(dims[0]) + " rows (shape " +
                shape_text(dims) + "), but the file " + holds +
                ": a size the file cannot hold (a damaged or edited file)");
  };
  if (H5Pget_layout(dcpl.get()) == H5D_CHUNKED) {
    const int rank = static_cast<int>(dims.size());
    std::vector<hsize_t> chunk(dims.size(), 0);
    if (H5Pget_chunk(dcpl.get(), rank, chunk.data()) != rank) fail(path, what);
    // Every row a writer wrote lies in an allocated chunk (HDF5 allocates
    // chunks as they are written): a dataset extended past its chunks reads
    // back fill values, never data.
    long double needed = 1;
    for (std::size_t i = 0; i < dims.size(); ++i) {
      if (chunk[i] == 0) fail(path, what);
      needed *= std::ceil(static_cast<long double>(dims[i]) / static_cast<long double>(chunk[i]));
    }
    const Handle space = own_space(H5Dget_space(ds), path, what);
    hsize_t stored = 0;
    check_status(H5Dget_num_chunks(ds, space.get(), &stored), path, what);
    if (static_cast<long double>(stored) < needed)
      refuse("stores " + std::to_string(stored) + " of the " +
             std::to_string(static_cast<unsigned long long>(needed)) + " chunks they need (" +
             std::to_string(chunk[0]) + " rows each)");
    return;
  }
  const Handle type = own_type(H5Dget_type(ds), path, what);
  const long double bytes = elements * static_cast<long double>(H5Tget_size(type.get()));
  const hsize_t stored = H5Dget_storage_size(ds);
  if (static_cast<long double>(stored) < bytes)
    refuse("stores " + std::to_string(stored) + " bytes of the " +
           std::to_string(static_cast<unsigned long long>(std::min<long double>(bytes, 1.8e19L))) +
           " they need");
}

void read_rows(hid_t ds, hsize_t first, hsize_t count, const std::vector<hsize_t>& row_dims,
               hid_t mem_type, void* out, const std::string& path, const char* name) {
  if (count == 0) return;
  const std::string what = std::string("reading ") + name;
  std::vector<hsize_t> offset{first}, cnt{count};
  for (const hsize_t d : row_dims) {
    offset.push_back(0);
    cnt.push_back(d);
  }
  const Handle file_space = own_space(H5Dget_space(ds), path, what);
  check_status(H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, offset.data(), nullptr,
                                   cnt.data(), nullptr),
               path, what);
  const Handle mem_space =
      own_space(H5Screate_simple(static_cast<int>(cnt.size()), cnt.data(), nullptr), path, what);
  check_status(H5Dread(ds, mem_type, mem_space.get(), file_space.get(), H5P_DEFAULT, out), path,
               what);
}

}  // namespace metrack::io::h5
