#pragma once
// Writing a SWMR file (io/session_h5): creating it with its metadata cache,
// starting SWMR writing, and the chunked columns with their chunk cache and
// flush policy.
#include <filesystem>
#include <optional>
#include <string>
#include <system_error>
#include <vector>

#include "io/session_h5/h5_handles.h"

namespace metrack::io::h5 {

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
    // chunk, so the file grows by the blocks left behind
    // (docs/results/performance.md#recording); an uncompressed chunk keeps
    // its size and place.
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

}  // namespace metrack::io::h5
