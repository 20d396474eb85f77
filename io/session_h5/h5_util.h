#pragma once
// Small RAII and error helpers over the HDF5 C API, private to io/session_h5.
//
// Errors: HDF5 reports through a per-thread error stack and, by default,
// prints it to stderr. Every public entry point of the session library holds a
// QuietErrors for its duration; a failed call is turned into a metrack::Error
// whose message names the file, what we were doing and the innermost HDF5
// description (the one that says e.g. "errno = 28, No space left on device").
#include <hdf5.h>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/error.h"

namespace metrack::io::h5 {

// Owns one hid_t; closes it with the matching H5?close.
class Handle {
 public:
  using Closer = herr_t (*)(hid_t);

  Handle() = default;
  Handle(hid_t id, Closer closer) noexcept : id_(id), closer_(closer) {}
  Handle(Handle&& other) noexcept : id_(other.id_), closer_(other.closer_) {
    other.id_ = H5I_INVALID_HID;
  }
  Handle& operator=(Handle&& other) noexcept;
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  ~Handle() { (void)close(); }

  hid_t get() const { return id_; }
  explicit operator bool() const { return id_ >= 0; }
  // Closes now; returns the close status (a file's close flushes and can fail).
  herr_t close() noexcept;

 private:
  hid_t id_ = H5I_INVALID_HID;
  Closer closer_ = nullptr;
};

// Saves the thread's automatic error printing, turns it off, restores it.
class QuietErrors {
 public:
  QuietErrors();
  ~QuietErrors();
  QuietErrors(const QuietErrors&) = delete;
  QuietErrors& operator=(const QuietErrors&) = delete;

 private:
  H5E_auto2_t func_ = nullptr;
  void* data_ = nullptr;
};

// The current thread's error stack, then cleared.
struct ErrorStack {
  std::string message;        // innermost description first, then the outermost
  std::vector<hid_t> minors;  // minor error numbers, innermost first
  bool has(hid_t minor) const;
};
ErrorStack take_error_stack();

// Throws metrack::Error("<file>: <what> (HDF5: <stack message>)").
[[noreturn]] void fail(const std::string& file, const std::string& what);
hid_t check(hid_t id, const std::string& file, const std::string& what);
void check_status(herr_t status, const std::string& file, const std::string& what);

Handle own_file(hid_t id, const std::string& file, const std::string& what);
Handle own_group(hid_t id, const std::string& file, const std::string& what);
Handle own_dataset(hid_t id, const std::string& file, const std::string& what);
Handle own_space(hid_t id, const std::string& file, const std::string& what);
Handle own_type(hid_t id, const std::string& file, const std::string& what);
Handle own_attr(hid_t id, const std::string& file, const std::string& what);
Handle own_plist(hid_t id, const std::string& file, const std::string& what);

// A UTF-8 variable-length string type (for attributes and datasets written
// before SWMR starts, which h5py reads as str).
Handle vl_string_type(const std::string& file);
// A UTF-8 fixed-length, null-terminated string type of `bytes` bytes (at
// most bytes - 1 characters).
Handle fixed_string_type(std::size_t bytes, const std::string& file);

// Attributes (created, never rewritten: SWMR forbids new objects later).
void write_attr(hid_t obj, const char* name, const std::string& value, const std::string& file);
void write_attr(hid_t obj, const char* name, const std::vector<std::string>& value,
                const std::string& file);
void write_attr(hid_t obj, const char* name, double value, const std::string& file);
void write_attr(hid_t obj, const char* name, std::int64_t value, const std::string& file);

bool has_attr(hid_t obj, const char* name);
// Strings: variable- or fixed-length, scalar. nullopt if the attribute is
// missing; throws if it exists but is not a string.
std::optional<std::string> read_string_attr(hid_t obj, const char* name, const std::string& file);
std::vector<std::string> read_string_array_attr(hid_t obj, const char* name,
                                                const std::string& file);
double read_double_attr(hid_t obj, const char* name, const std::string& file);
std::int64_t read_int_attr(hid_t obj, const char* name, const std::string& file);

void write_string_dataset(hid_t loc, const char* name, const std::string& value,
                          const std::string& file);
std::string read_string_dataset(hid_t loc, const char* name, const std::string& file);

bool link_exists(hid_t loc, const char* path);

// ---- writing ----------------------------------------------------------

// Creates a new file for SWMR writing (latest file format, locked where the
// file system can lock); never replaces one: "<path>: file exists; <what> is
// never overwritten (choose a new name)", "<path>: cannot create <the_file>
// (HDF5: ...)". The caller holds a QuietErrors.
Handle create_new_file(const std::string& path, const std::string& what,
                       const std::string& the_file);
// The file's descriptor under HDF5's sec2 driver (for fsync), or -1.
int file_descriptor(hid_t file);

// The end of creating a SWMR file: make_contents() creates every object (SWMR
// forbids creating any later), then SWMR writing starts; returns the file's
// descriptor (for fsync). On any failure close_handles() runs and the file,
// which the caller created (O_EXCL), is removed before the error propagates.
// `reopen_columns` runs once SWMR writing has started (see Column::reopen).
template <typename MakeContents, typename ReopenColumns, typename CloseHandles>
int start_swmr_writing(hid_t file, const std::string& path, MakeContents make_contents,
                       ReopenColumns reopen_columns, CloseHandles close_handles) {
  try {
    make_contents();
    check_status(H5Fstart_swmr_write(file), path, "starting SWMR writing");
    reopen_columns();
    return file_descriptor(file);
  } catch (...) {
    close_handles();
    std::error_code ec;
    std::filesystem::remove(path, ec);
    throw;
  }
}

// Extensible datasets.

// One chunked dataset (shuffle + deflate + fletcher32), extended along its
// first (unlimited) dimension. Rows are staged in memory and written in
// blocks: one H5Dset_extent + H5Dwrite per block instead of per row. Created
// before SWMR writing starts (SWMR allows no new objects); extended and
// written while it runs.
class Column {
 public:
  Column() = default;
  // `row_dims`: the dimensions after the first; `fill_value` (memory type)
  // or nullptr for HDF5's zero fill.
  Column(hid_t file, const char* name, hid_t file_type, hid_t mem_type, std::size_t row_bytes,
         std::vector<hsize_t> row_dims, hsize_t chunk_rows, int deflate_level,
         const void* fill_value, const std::string& path);

  void stage(const void* rows, std::size_t count);
  std::size_t staged_rows() const { return staged_.size() / row_bytes_; }
  std::size_t staged_bytes() const { return staged_.size(); }
  bool chunk_ready() const { return staged_rows() >= chunk_rows_; }
  hsize_t rows_on_disk() const { return rows_on_disk_; }

  // Which of the staged rows write_staged() writes.
  enum class Tail {
    kAll,          // every one
    kWholeChunks,  // those up to the last chunk boundary; the rest stays staged
    // kWholeChunks if the column is compressed, else kAll. A compressed
    // partial chunk is compressed again and rewritten elsewhere each time it
    // grows, and HDF5 cannot reuse the smaller freed block for the bigger
    // chunk (raw samples flushed every 0.5 s made files ~10 % bigger); an
    // uncompressed chunk keeps its size and place.
    kWholeChunksIfCompressed,
  };
  void write_staged(const std::string& path, Tail tail = Tail::kAll);
  // Reopens the dataset with this column's chunk cache. H5Fstart_swmr_write
  // reopens every open dataset with the file's default cache (521 chunks or
  // 1 MB each, HDFGroup/hdf5#1730), dropping the one set at creation; call
  // this right after it.
  void reopen(hid_t file, const std::string& path);
  void flush(const std::string& path);
  // True once enough chunks were written since the last flush() that more
  // writes could push one of them out of the chunk cache. The writer then
  // flushes every column: a chunk must reach the disk only in a complete
  // flush, because one written earlier (by eviction) enters the chunk index,
  // and when the disk then fills up, closing the file records that index with
  // chunks that never arrived (SmallFilesystem.NoHeadroomStillLeavesAReadable
  // File: the last rows read back as fill values).
  bool flush_due() const;
  // After a complete flush: these rows are on disk.
  void mark_durable() { durable_rows_ = rows_on_disk_; }
  // After a write error: shrink back to the rows of the last complete flush.
  // Shrinking drops the cached chunks past that point unwritten, so closing
  // the file cannot record an extent whose chunks never reached the disk
  // (seen with ENOSPC: the extent survived, the chunk read back as zeros).
  bool roll_back();
  herr_t close() { return ds_.close(); }

 private:
  Handle ds_;
  const char* name_ = "";
  hid_t mem_type_ = H5I_INVALID_HID;
  std::size_t row_bytes_ = 1;
  std::vector<hsize_t> row_dims_;
  hsize_t chunk_rows_ = 1;
  bool compressed_ = false;
  std::string hdf5_path_;  // absolute, for reopen()
  hsize_t rows_on_disk_ = 0;
  // The first chunk written since the last flush(), if any was.
  std::optional<hsize_t> first_dirty_chunk_;
  hsize_t durable_rows_ = 0;
  std::vector<unsigned char> staged_;
};

// Rewrites the value of a fixed-length string attribute created before SWMR
// started (allowed while SWMR writing: same size, no new object). The value
// is cut at a UTF-8 character boundary to fit `bytes` - 1 bytes.
void create_fixed_string_attr(hid_t obj, const char* name, hid_t type, std::size_t bytes,
                              const std::string& file);
void rewrite_fixed_string_attr(hid_t obj, const char* name, hid_t type, std::size_t bytes,
                               const std::string& value, const std::string& file);
// Cuts `s` to at most max_bytes without splitting a UTF-8 sequence.
std::string utf8_prefix(const std::string& s, std::size_t max_bytes);

// ---- reading: checks before HDF5, and typed rows ------------------------

// Checks the superblock (signature, version, sizes, lookup3 checksum) and
// every global-heap collection near the start of the file before HDF5 reads
// them (HDF5 checks neither; a flipped size in the heap crashed libhdf5
// 1.10). Throws "<path>: truncated or damaged (...)".
void check_superblock(const std::string& path);
void check_global_heaps(const std::string& path);

// Opens `path` read-only after the checks above: plainly, or, for a file
// whose writer never closed it (HDF5's status flag), in SWMR read mode, which
// writes nothing; *recovered tells which. `noun` completes "not an HDF5
// file, so not a <noun>". Throws metrack::Error naming the file.
Handle open_for_reading(const std::string& path, const std::string& noun, bool* recovered);


// "<path>: truncated or damaged (<detail>)".
[[noreturn]] void damaged(const std::string& path, const std::string& detail);
// Strips "path: " from an Error raised by these helpers, to reword it.
std::string detail_of(const std::string& path, const std::exception& e);

// A file whose layout metrack did not write: said as it is, not as "damaged".
class ForeignLayout : public Error {
 public:
  using Error::Error;
};

// The type a dataset of a layout is stored as. HDF5 would convert an int32
// or bool dataset to float silently; a file whose datasets have other types
// was not written by metrack and is refused.
struct StoredType {
  H5T_class_t cls;
  std::size_t bytes;
  const char* text;  // "float64", "a 128-byte string"
};
std::string describe_type(hid_t type);
std::vector<hsize_t> dims_of(hid_t ds, const std::string& path, const char* name);
std::string shape_text(const std::vector<hsize_t>& dims);

// Opens `name`, checks its stored type against `want` (ForeignLayout: "<path>:
// <name> is stored as int32, <writer> stores float64 (a file not written by
// metrack?)") and that its dims after the first are `row_dims`; *rows = the
// first dim.
Handle open_rows(hid_t file, const char* name, const std::vector<hsize_t>& row_dims,
                 const StoredType& want, const std::string& writer, const std::string& path,
                 hsize_t* rows);
// Refuses (naming the file, the dataset and both counts) a dataset whose
// extent `dims` the file cannot hold: a chunked one with fewer allocated
// chunks than its rows need, a contiguous one with less storage. A 7.5 MB
// file resized to 1e12 rows is refused here, before any loop or allocation
// sized by the count. open_rows checks it.
void check_rows_stored(hid_t ds, const std::vector<hsize_t>& dims, const std::string& path,
                       const char* name);
// Reads rows [first, first + count) of a dataset opened by open_rows.
void read_rows(hid_t ds, hsize_t first, hsize_t count, const std::vector<hsize_t>& row_dims,
               hid_t mem_type, void* out, const std::string& path, const char* name);

}  // namespace metrack::io::h5
