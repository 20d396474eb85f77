#pragma once
// RAII ids and errors over the HDF5 C API, private to io/session_h5.
//
// Errors: HDF5 reports through a per-thread error stack and, by default,
// prints it to stderr. Every public entry point of the session library holds a
// QuietErrors for its duration; a failed call is turned into a metrack::Error
// whose message names the file, what we were doing and the innermost HDF5
// description (the one that says e.g. "errno = 28, No space left on device").
#include <hdf5.h>

#include <exception>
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

// "<path>: truncated or damaged (<detail>)".
[[noreturn]] void damaged(const std::string& path, const std::string& detail);
// Strips "path: " from an Error raised by these helpers, to reword it.
std::string detail_of(const std::string& path, const std::exception& e);

}  // namespace metrack::io::h5
