#pragma once
// metrack's version, one place for --version and for what files record
// (session, characterization session and calibration set `software_version`,
// BIDS GeneratedBy, the clinician report).
//   version():        the project version from CMake's project(), "0.2.0"
//   git_describe():   `git describe --always --dirty` of the source tree when the
//                     build came from a git checkout ("365d5d6-dirty"), else ""
//   version_string(): "0.2.0 (git 365d5d6-dirty)", or "0.2.0" without git
// The git part is found at build time (cmake/metrack_git_describe.cmake) and
// compiled into io/version.cpp alone: a new commit recompiles one file.

namespace metrack::io {

const char* version();
const char* git_describe();
const char* version_string();

}  // namespace metrack::io
