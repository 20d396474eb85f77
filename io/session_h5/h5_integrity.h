#pragma once
// Checks before HDF5 reads a file (io/session_h5): the superblock, the global
// heaps, a dataset's extent against its storage; and the read-only open that
// runs them.
#include <string>
#include <vector>

#include "io/session_h5/h5_handles.h"

namespace metrack::io::h5 {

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

// Refuses (naming the file, the dataset and both counts) a dataset whose
// extent `dims` the file cannot hold: a chunked one with fewer allocated
// chunks than its rows need, a contiguous one with less storage. A 7.5 MB
// file resized to 1e12 rows is refused here, before any loop or allocation
// sized by the count. open_rows checks it.
void check_rows_stored(hid_t ds, const std::vector<hsize_t>& dims, const std::string& path,
                       const char* name);

}  // namespace metrack::io::h5
