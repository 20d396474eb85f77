#include "io/plugin_library.h"

#include <dlfcn.h>

#include <filesystem>
#include <map>
#include <mutex>
#include <system_error>

#include "core/error.h"
#include "io/version.h"

#ifndef METRACK_PLUGIN_RELATIVE_DIR
#error "METRACK_PLUGIN_RELATIVE_DIR (bin/ to the installed plugins) is defined by io/CMakeLists.txt"
#endif

namespace metrack::io {

namespace {

namespace fs = std::filesystem;

// The running program's folder: /proc/self/exe resolves symbolic links, as
// the dynamic linker's $ORIGIN does.
fs::path program_dir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path() : exe.parent_path();
}

std::string joined(const std::vector<std::string>& dirs) {
  std::string s;
  for (std::size_t i = 0; i < dirs.size(); ++i) s += (i ? ", " : "") + dirs[i];
  return s;
}

// Loaded plugins by file name, each once per process (never unloaded: their
// code may still be on a caller's stack, and Qt does not survive an unload).
std::mutex& loaded_mutex() {
  static std::mutex m;
  return m;
}
std::map<std::string, void*>& loaded() {
  static std::map<std::string, void*> handles;
  return handles;
}

void* open_plugin(const std::string& file, const std::string& needed_for) {
  const std::vector<std::string> dirs = plugin_search_dirs();
  for (const auto& dir : dirs) {
    const fs::path path = fs::path(dir) / file;
    std::error_code ec;
    if (!fs::is_regular_file(path, ec)) continue;
    // RTLD_NOW: a missing symbol is this message now, not a crash later.
    void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (handle == nullptr) {
      const char* why = dlerror();
      throw Error(path.string() + ": cannot load the plugin (" + needed_for +
                  "): " + (why != nullptr ? why : "unknown error"));
    }
    using BuildFn = const char* (*)();
    const auto build = reinterpret_cast<BuildFn>(dlsym(handle, METRACK_PLUGIN_BUILD_SYMBOL));
    if (build == nullptr) {
      dlclose(handle);
      throw Error(path.string() + ": not a metrack plugin (no " METRACK_PLUGIN_BUILD_SYMBOL ")");
    }
    const std::string theirs = build(), ours = version_string();
    if (theirs != ours) {
      dlclose(handle);
      throw Error(path.string() + ": built from metrack " + theirs + ", this program is metrack " +
                  ours + ": the plugin and the program must come from one build");
    }
    return handle;
  }
  throw Error(needed_for + " needs the plugin " + file + ", which is not in " + joined(dirs) +
              " (reinstall metrack, or build the target " + fs::path(file).stem().string() + ")");
}

}  // namespace

std::vector<std::string> plugin_search_dirs() {
  const fs::path dir = program_dir();
  if (dir.empty()) return {};
  return {dir.string(), (dir / METRACK_PLUGIN_RELATIVE_DIR).lexically_normal().string()};
}

void* load_plugin_entry(const std::string& file, const char* entry, const std::string& needed_for) {
  const std::lock_guard lock(loaded_mutex());
  void*& handle = loaded()[file];
  if (handle == nullptr) handle = open_plugin(file, needed_for);
  void* fn = dlsym(handle, entry);
  if (fn == nullptr) throw Error(file + ": the plugin has no " + std::string(entry));
  return fn;
}

}  // namespace metrack::io
