#include "io/output_file.h"

#include <fcntl.h>
#include <stdio.h>  // renameat2 (glibc >= 2.28)
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>

#include "core/error.h"

namespace metrack::io {

namespace fs = std::filesystem;

namespace {

std::string lower_extension(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

bool one_of(const std::string& ext, std::initializer_list<const char*> list) {
  return std::any_of(list.begin(), list.end(), [&](const char* e) { return ext == e; });
}

const std::initializer_list<const char*> kAudioExt = {".wav",  ".wave", ".w64",  ".rf64", ".caf",
                                                      ".flac", ".aif",  ".aiff", ".ogg"};
const std::initializer_list<const char*> kSessionExt = {".h5", ".hdf5"};
const std::initializer_list<const char*> kTableExt = {".tsv", ".csv"};

void check_kind(const std::string& path, FileKind kind, const std::string& what) {
  const std::string ext = lower_extension(path);
  const auto refuse = [&](const std::string& expected) {
    throw Error(what + " " + path + ": " + expected);
  };
  switch (kind) {
    case FileKind::kAny:
      return;
    case FileKind::kTsv:
      if (one_of(ext, kAudioExt) || one_of(ext, kSessionExt) || ext == ".json")
        refuse("a " + ext + " name for a tab-separated table; name it .tsv");
      return;
    case FileKind::kJson:
      if (one_of(ext, kAudioExt) || one_of(ext, kSessionExt) || one_of(ext, kTableExt))
        refuse("a " + ext + " name for a JSON file; name it .json");
      return;
    case FileKind::kAudio:
      if (!one_of(ext, kAudioExt))
        refuse("an audio file needs one of the extensions .wav .w64 .rf64 .caf .flac");
      return;
    case FileKind::kSession:
      if (!one_of(ext, kSessionExt)) refuse("a session is an HDF5 file; name it .h5");
      return;
  }
}

std::string folder_of(const std::string& path) {
  const fs::path parent = fs::path(path).parent_path();
  return parent.empty() ? std::string(".") : parent.string();
}

std::string errno_text(int e) {
  return std::strerror(e);
}

// "20261216T021530Z"
std::string utc_stamp() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y%m%dT%H%M%SZ", &tm);
  return buf;
}

void fsync_path(const std::string& path, int flags) {
  const int fd = ::open(path.c_str(), flags | O_CLOEXEC);
  if (fd < 0) return;  // nothing to flush that we could reach
  (void)::fsync(fd);
  ::close(fd);
}

}  // namespace

bool same_file(const std::string& a, const std::string& b) {
  if (a.empty() || b.empty()) return false;
  std::error_code ec;
  const bool same = fs::equivalent(a, b, ec);
  return !ec && same;
}

bool same_path(const std::string& a, const std::string& b) {
  if (a.empty() || b.empty()) return false;
  if (same_file(a, b)) return true;
  std::error_code ec;
  const fs::path pa = fs::weakly_canonical(fs::absolute(a, ec), ec);
  if (ec) return false;
  const fs::path pb = fs::weakly_canonical(fs::absolute(b, ec), ec);
  return !ec && pa == pb;
}

void check_output_path(const std::string& path, const std::vector<std::string>& inputs, bool force,
                       FileKind kind, const std::string& what) {
  if (path.empty()) throw Error(what + ": no file name given");
  for (const auto& in : inputs)
    if (same_file(path, in))
      throw Error(what + " " + path + ": is " + (in == path ? "also" : "the same file as") +
                  " an input of this run" + (in == path ? "" : " (" + in + ")") +
                  "; an output never replaces an input: choose another name");
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (fs::is_directory(st)) throw Error(what + " " + path + ": is a folder; give a file name");
  check_kind(path, kind, what);
  if (fs::exists(fs::symlink_status(path, ec)) && !force)
    throw Error(what + " " + path +
                (kind == FileKind::kSession
                     ? ": exists; metrack never overwrites a recording (choose another name)"
                     : ": exists; choose another name (--force replaces it)"));
  const std::string folder = folder_of(path);
  if (!fs::is_directory(folder, ec))
    throw Error(what + " " + path + ": folder " + folder + " does not exist");
  if (::access(folder.c_str(), W_OK | X_OK) != 0)
    throw Error(what + " " + path + ": folder " + folder + " is not writable (" +
                errno_text(errno) + ")");
}

OutputFile::OutputFile(const std::string& path, const std::vector<std::string>& inputs, bool force,
                       FileKind kind, const std::string& what)
    : path_(path), target_(path), force_(force) {
  check_output_path(path, inputs, force, kind, what);
  std::error_code ec;
  // Forced over a symlink: replace the file it points to, keep the link.
  if (fs::is_symlink(fs::symlink_status(path, ec))) {
    const fs::path real = fs::canonical(path, ec);
    if (!ec) target_ = real.string();
  }
  static std::atomic<unsigned> counter{0};
  const fs::path target(target_);
  const std::string folder = folder_of(target_);
  for (int attempt = 0; attempt < 100 && temp_.empty(); ++attempt) {
    const std::string name = "." + target.filename().string() + ".partial-" +
                             std::to_string(::getpid()) + "-" + std::to_string(counter++);
    const std::string candidate = (fs::path(folder) / name).string();
    const int fd = ::open(candidate.c_str(), O_CREAT | O_EXCL | O_WRONLY | O_CLOEXEC, 0666);
    if (fd >= 0) {
      ::close(fd);
      temp_ = candidate;
    } else if (errno != EEXIST) {
      throw Error(what + " " + path + ": cannot create a file in " + folder + " (" +
                  errno_text(errno) + ")");
    }
  }
  if (temp_.empty()) throw Error(what + " " + path + ": no free temporary name in " + folder);
}

OutputFile::OutputFile(OutputFile&& other) noexcept
    : path_(std::move(other.path_)),
      target_(std::move(other.target_)),
      temp_(std::move(other.temp_)),
      force_(other.force_),
      committed_(other.committed_) {
  other.temp_.clear();
  other.committed_ = true;
}

OutputFile::~OutputFile() {
  if (!committed_ && !temp_.empty()) ::unlink(temp_.c_str());
}

void OutputFile::sync_temp() const {
  fsync_path(temp_, O_RDONLY);
}

void OutputFile::rename_into_place(bool replace) {
  int rc = 0;
  if (replace) {
    rc = ::rename(temp_.c_str(), target_.c_str());
  } else {
    rc = ::renameat2(AT_FDCWD, temp_.c_str(), AT_FDCWD, target_.c_str(), RENAME_NOREPLACE);
    if (rc != 0 && (errno == EINVAL || errno == ENOSYS)) {
      // A filesystem without RENAME_NOREPLACE: link() refuses an existing name too.
      rc = ::link(temp_.c_str(), target_.c_str());
      if (rc == 0) ::unlink(temp_.c_str());
    }
  }
  if (rc != 0) {
    const int e = errno;
    ::unlink(temp_.c_str());
    temp_.clear();
    if (e == EEXIST)
      throw Error(path_ +
                  ": a file of that name appeared while metrack was writing it; it is "
                  "left as it is (--force replaces it)");
    throw Error(path_ + ": cannot put the finished file in place (" + errno_text(e) + ")");
  }
  committed_ = true;
  fsync_path(folder_of(target_), O_RDONLY | O_DIRECTORY);
}

void OutputFile::commit() {
  if (committed_) throw Error(path_ + ": committed twice");
  sync_temp();
  rename_into_place(force_);
}

std::string OutputFile::commit_keeping_backup() {
  if (committed_) throw Error(path_ + ": committed twice");
  sync_temp();
  std::error_code ec;
  std::string backup;
  if (fs::exists(target_, ec)) {
    const std::string stem = target_ + ".bak-" + utc_stamp();
    backup = stem;
    for (int n = 2; fs::exists(fs::symlink_status(backup, ec)); ++n)
      backup = stem + "-" + std::to_string(n);
    // A hard link keeps the old file under the backup name at no cost; where
    // the filesystem has none, a copy.
    if (::link(target_.c_str(), backup.c_str()) != 0) {
      fs::copy_file(target_, backup, fs::copy_options::none, ec);
      if (ec) {
        ::unlink(temp_.c_str());
        temp_.clear();
        throw Error(path_ + ": cannot keep the old file as " + backup + " (" + ec.message() +
                    "); nothing was changed");
      }
    }
  }
  rename_into_place(true);
  return backup;
}

void write_text(const OutputFile& out, const std::string& text) {
  std::ofstream f(out.temp_path(), std::ios::binary | std::ios::trunc);
  f << text;
  f.close();
  if (!f) throw Error(out.path() + ": write failed (disk full?)");
}

void write_text_output(const std::string& path, const std::string& text,
                       const std::vector<std::string>& inputs, bool force, FileKind kind,
                       const std::string& what) {
  OutputFile out(path, inputs, force, kind, what);
  write_text(out, text);
  out.commit();
}

void make_output_folder(const std::string& dir) {
  if (dir.empty()) throw Error("--out: no output folder given");
  std::error_code ec;
  const fs::file_status st = fs::status(dir, ec);
  if (fs::exists(st) && !fs::is_directory(st))
    throw Error("--out " + dir +
                ": is a file, expected a folder (the command writes several files into it)");
  fs::create_directories(dir, ec);
  if (ec) throw Error("--out " + dir + ": cannot create the folder (" + ec.message() + ")");
}

}  // namespace metrack::io
