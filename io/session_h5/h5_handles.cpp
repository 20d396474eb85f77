#include "io/session_h5/h5_handles.h"

#include <algorithm>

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

void damaged(const std::string& path, const std::string& detail) {
  throw Error(path + ": truncated or damaged (" + detail + ")");
}

std::string detail_of(const std::string& path, const std::exception& e) {
  std::string msg = e.what();
  const std::string prefix = path + ": ";
  if (msg.rfind(prefix, 0) == 0) msg.erase(0, prefix.size());
  return msg;
}

}  // namespace metrack::io::h5
