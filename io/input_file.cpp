#include "io/input_file.h"

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <iterator>

#include "core/error.h"

namespace metrack::io {

namespace fs = std::filesystem;

void check_input_file(const std::string& path, const std::string& what) {
  if (path.empty()) throw Error(what + ": no file name given");
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (!fs::exists(st)) {
    if (fs::is_symlink(fs::symlink_status(path, ec)))
      throw Error(path + ": " + what + ": a symlink to a file that does not exist");
    throw Error(path + ": " + what + ": no such file");
  }
  if (fs::is_directory(st)) throw Error(path + ": " + what + ": is a folder, not a file");
  if (!fs::is_regular_file(st)) throw Error(path + ": " + what + ": not a regular file");
  if (::access(path.c_str(), R_OK) != 0)
    throw Error(path + ": " + what + ": cannot be read (" + std::strerror(errno) + ")");
}

void check_input_size(const std::string& path, const std::string& what, std::uintmax_t max_bytes) {
  std::error_code ec;
  const std::uintmax_t size = fs::file_size(path, ec);
  if (ec || size <= max_bytes) return;
  const std::string limit = max_bytes >= (std::uintmax_t{1} << 20)
                                ? std::to_string(max_bytes >> 20) + " MB"
                                : std::to_string(max_bytes) + " bytes";
  throw Error(path + ": " + what + ": " + std::to_string(size) + " bytes, more than the " + limit +
              " that such a file may have: the wrong file?");
}

std::ifstream open_input(const std::string& path, const std::string& what,
                         std::uintmax_t max_bytes) {
  check_input_file(path, what);
  check_input_size(path, what, max_bytes);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": " + what + ": cannot open (" + std::strerror(errno) + ")");
  return in;
}

std::string read_text_input(const std::string& path, const std::string& what,
                            std::size_t max_bytes) {
  std::ifstream in = open_input(path, what, max_bytes);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  check_read_ok(in, path);
  return text;
}

void check_read_ok(const std::istream& in, const std::string& path) {
  if (in.bad()) throw Error(path + ": read error (" + std::strerror(errno) + ")");
}

}  // namespace metrack::io
