#pragma once
// Helpers over the HDF5 C API, private to io/session_h5: string types,
// attributes, string datasets, typed rows. Also the umbrella of the other
// helpers, which its users get with it: h5_handles.h (ids, errors),
// h5_column_writer.h (SWMR files and their columns), h5_integrity.h (checks
// before HDF5 reads a file).
#include <hdf5.h>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/error.h"
#include "io/session_h5/h5_column_writer.h"
#include "io/session_h5/h5_handles.h"
#include "io/session_h5/h5_integrity.h"

namespace metrack::io::h5 {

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

// Rewrites the value of a fixed-length string attribute created before SWMR
// started (allowed while SWMR writing: same size, no new object). The value
// is cut at a UTF-8 character boundary to fit `bytes` - 1 bytes.
void create_fixed_string_attr(hid_t obj, const char* name, hid_t type, std::size_t bytes,
                              const std::string& file);
void rewrite_fixed_string_attr(hid_t obj, const char* name, hid_t type, std::size_t bytes,
                               const std::string& value, const std::string& file);
// Cuts `s` to at most max_bytes without splitting a UTF-8 sequence.
std::string utf8_prefix(const std::string& s, std::size_t max_bytes);

// ---- reading typed rows ------------------------------------------------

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
// Reads rows [first, first + count) of a dataset opened by open_rows.
void read_rows(hid_t ds, hsize_t first, hsize_t count, const std::vector<hsize_t>& row_dims,
               hid_t mem_type, void* out, const std::string& path, const char* name);

}  // namespace metrack::io::h5
