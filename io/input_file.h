#pragma once
// Opening a file a user named, with one message that names it when it cannot
// be read: missing, a folder, not a regular file, no permission, an I/O error.
// Every reader of a user's file (rig, calibration, reference, distances,
// audio, session) starts here, so none of them can fail with a bare library
// message such as "basic_filebuf::underflow".
#include <fstream>
#include <string>

namespace metrack::io {

// Throws metrack::Error "<path>: <what>: <problem>" unless `path` is an
// existing regular file (or a symlink to one) that this process may read.
void check_input_file(const std::string& path, const std::string& what);

// check_input_file, then an open stream (binary, so CRLF files keep their
// bytes; the readers strip a trailing '\r').
std::ifstream open_input(const std::string& path, const std::string& what);

// The whole file as text; refuses files over max_bytes (a rig or a
// calibration is a few kB: a 2 GB file given by mistake is not read in).
std::string read_text_input(const std::string& path, const std::string& what,
                            std::size_t max_bytes = std::size_t{64} << 20);

// After reading `in` to its end: throws naming `path` if the stream reports
// an I/O error (as opposed to the end of the file).
void check_read_ok(const std::istream& in, const std::string& path);

}  // namespace metrack::io
