#include "io/version.h"

#include "metrack_git_describe.h"  // generated: METRACK_GIT_DESCRIBE

#ifndef METRACK_VERSION
#error "METRACK_VERSION (the project version) is defined by io/CMakeLists.txt"
#endif

namespace metrack::io {

namespace {
constexpr const char kGit[] = METRACK_GIT_DESCRIBE;
}  // namespace

const char* version() {
  return METRACK_VERSION;
}

const char* git_describe() {
  return kGit;
}

const char* version_string() {
  if constexpr (sizeof(kGit) == 1) {
    return METRACK_VERSION;
  } else {
    return METRACK_VERSION " (git " METRACK_GIT_DESCRIBE ")";
  }
}

}  // namespace metrack::io
