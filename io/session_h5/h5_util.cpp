#include "io/session_h5/h5_util.h"

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <system_error>

namespace metrack::io::h5 {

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
  // whatever length it finds before it looks for the heap object, which for a
  // damaged length takes seconds and gigabytes (docs/results/reliability.md#fuzzing).
  // A string cannot be longer than the file that holds it.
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
