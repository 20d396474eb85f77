#pragma once
// For the one source file of a plugin that holds its extern "C" entry:
// METRACK_PLUGIN_EXPORT marks it visible (plugins are built with hidden
// visibility), and METRACK_DEFINE_PLUGIN_BUILD() defines the build check that
// io::load_plugin_entry() reads (io/plugin_library.h).
#include "io/version.h"

#define METRACK_PLUGIN_EXPORT extern "C" __attribute__((visibility("default")))

#define METRACK_DEFINE_PLUGIN_BUILD()                        \
  METRACK_PLUGIN_EXPORT const char* metrack_plugin_build() { \
    return ::metrack::io::version_string();                  \
  }
