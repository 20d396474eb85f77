#pragma once
// A file's SHA-256 (OpenSSL's libcrypto), so that a calibration set can name
// exactly which recordings it was trained on.
#include <string>

namespace metrack::io {

// Lower-case hex of the SHA-256 of the whole file, read in blocks. Throws
// metrack::Error naming the file when it cannot be read.
std::string sha256_of_file(const std::string& path);

}  // namespace metrack::io
