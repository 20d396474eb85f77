#include "io/session_h5/h5_integrity.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <system_error>

#include "io/session_h5/h5_util.h"

namespace metrack::io::h5 {

namespace {

// Attempts at reading a piece of metadata whose checksum fails, in SWMR read
// mode (HDF5's default there is 100, to ride out a writer's concurrent
// update). A damaged file must fail fast, not be read a hundred times over
// (docs/results/reliability.md#fuzzing).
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

}  // namespace metrack::io::h5
