#include "io/session_h5/h5_util.h"

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>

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

}  // namespace metrack::io::h5
