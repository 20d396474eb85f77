#pragma once
// A plugin: a MODULE library built with this program (metrack-report.so,
// metrack-portaudio.so), loaded on first use so that a command that does not
// need it never loads it or the shared libraries it links
// (docs/dev/decisions/0033-plugins-for-qt-and-portaudio.md).
//
// Where: the folder of the running program (the build tree puts plugins beside
// build/app/metrack), then the program's folder joined with
// METRACK_PLUGIN_RELATIVE_DIR (the installed layout, bin/ -> lib/.../metrack/).
// A plugin is refused unless it was built from the same source as the program
// (its metrack_plugin_build() equals io::version_string()): what crosses the
// boundary are C++ types, so only the same build may pair.
//
// Thread notes: load_plugin_entry() may be called from any thread; each file is
// loaded once per process and never unloaded.
#include <string>
#include <vector>

namespace metrack::io {

// The folders searched for a plugin, in order.
std::vector<std::string> plugin_search_dirs();

// Loads `file` (e.g. "metrack-report.so") and returns its extern "C" function
// `entry`. Throws metrack::Error naming the file, the folders searched and
// `needed_for` (what the caller wanted it for) when the file is missing, does
// not load, lacks the entry, or comes from another build.
void* load_plugin_entry(const std::string& file, const char* entry, const std::string& needed_for);

}  // namespace metrack::io

// What every plugin exports beside its entry: the io::version_string() it was
// built with (io/plugin_entry.h defines it).
#define METRACK_PLUGIN_BUILD_SYMBOL "metrack_plugin_build"
