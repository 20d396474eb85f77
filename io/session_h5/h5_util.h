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
#include <optional>
#include <string>
#include <vector>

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

}  // namespace metrack::io::h5
