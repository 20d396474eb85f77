#pragma once
// Opening a file a user named, with one message that names it when it cannot
// be read: missing, a folder, not a regular file (a FIFO, a device such as
// /dev/zero, a socket: reading one could block or never end), no permission,
// larger than such a file can be, an I/O error.
// Every reader of a user's file (rig, calibration, reference, distances,
// audio, annotations; HDF5 files through io/session_h5/h5_integrity.h's
// open_for_reading, which makes the same checks) starts here, so none of
// them can fail with a bare library message such as
// "basic_filebuf::underflow", block on a FIFO or read /dev/zero forever.
#include <cstdint>
#include <fstream>
#include <string>

namespace metrack::io {

// Throws metrack::Error "<path>: <what>: <problem>" unless `path` is an
// existing regular file (or a symlink to one) that this process may read.
void check_input_file(const std::string& path, const std::string& what);

// The largest table (distances, reference, pose TSV) open_input reads: a
// ten-hour recording's distances take some 350 MB.
constexpr std::uintmax_t kMaxTableBytes = std::uintmax_t{1} << 30;

// Throws metrack::Error "<path>: <what>: N bytes, more than the LIMIT that
// such a file may have" when the file is larger than max_bytes.
void check_input_size(const std::string& path, const std::string& what, std::uintmax_t max_bytes);

// check_input_file and check_input_size, then an open stream (binary, so
// CRLF files keep their bytes; the readers strip a trailing '\r').
std::ifstream open_input(const std::string& path, const std::string& what,
                         std::uintmax_t max_bytes = kMaxTableBytes);

// The whole file as text; refuses files over max_bytes (a rig or a
// calibration is a few kB: a 2 GB file given by mistake is not read in).
std::string read_text_input(const std::string& path, const std::string& what,
                            std::size_t max_bytes = std::size_t{64} << 20);

// After reading `in` to its end: throws naming `path` if the stream reports
// an I/O error (as opposed to the end of the file).
void check_read_ok(const std::istream& in, const std::string& path);

}  // namespace metrack::io
