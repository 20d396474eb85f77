#include "io/session_h5/h5_column_writer.h"

#include <filesystem>
#include <system_error>

namespace metrack::io::h5 {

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
  // 32 MB, which a long recording's chunk indices (one entry per 32 frames or
  // 0.1 s of raw samples, ~10^5 an hour) fill, so the recorder's memory would
  // grow with the length of the session
  // (docs/results/performance.md#recorder-memory-over-long-recordings).
  // Entries are flushed every 0.5 s anyway, so a small cache only evicts
  // clean index blocks, which are rarely read again.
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
// 1 MB per dataset) keeps ~3 minutes of a small column's chunks in memory
// (docs/results/performance.md#recorder-memory-over-long-recordings); and
// room for the chunks of one flush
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

}  // namespace metrack::io::h5
