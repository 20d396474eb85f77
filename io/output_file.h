#pragma once
// How every metrack command and view writes a file: a user's files are sacred.
//
// Rules (docs/user/your-files.md):
//  1. An output never replaces an input of the same run: the same path, another
//     spelling of it, a symlink or a hard link to it are all refused.
//  2. An existing output is refused unless the run is forced (--force).
//  3. The content goes to a temporary file in the output's own folder
//     (".NAME.partial-PID-N"); commit() flushes it to disk and renames it onto
//     NAME in one step. A failed or interrupted run therefore leaves the old
//     file as it was and no partial one. Without force the rename itself
//     refuses a file that appeared meanwhile (renameat2 RENAME_NOREPLACE).
//  4. An output's extension must not belong to another kind of file (a
//     distances table named .wav, a session named .wav).
//
// Lifecycle: construct (runs the checks, reserves the temporary file; throws
// metrack::Error naming the path) -> write temp_path() with any writer
// (ofstream, libsndfile) and close that writer -> commit() once -> destructor
// removes the temporary file unless it was committed (an exception or a
// cancel on the way leaves nothing behind).
//
// Sessions are the one exception to rule 3: they are written in place under
// their final name, because a recording must survive a crash or power loss
// (SWMR, flushed twice a second), and a temporary name would hide it. They
// still obey rules 1, 2 (never forced: a session is never replaced) and 4,
// through check_output_path().
#include <string>
#include <vector>

namespace metrack::io {

enum class FileKind {
  kAny,
  kTsv,      // distances, pose, reference tables
  kJson,     // rig, calibration, characterization
  kAudio,    // libsndfile: .wav .w64 .rf64 .caf .flac
  kSession,  // HDF5: .h5 .hdf5
};

// True when both paths name the same existing file (also through symlinks,
// hard links, "./a" vs "a"); false when either does not exist.
bool same_file(const std::string& a, const std::string& b);

// same_file, or the same name once both are made absolute and normalized
// (for outputs that do not exist yet: two outputs of one run must differ).
bool same_path(const std::string& a, const std::string& b);

// The checks of rules 1, 2 and 4 for `path`; `what` names the output in
// messages ("--out", "the calibration"). Throws metrack::Error.
void check_output_path(const std::string& path, const std::vector<std::string>& inputs, bool force,
                       FileKind kind, const std::string& what = "output");

// A command's output folder (simulate --out DIR): created with its parents if
// missing; an existing file of that name is an error.
void make_output_folder(const std::string& dir);

class OutputFile {
 public:
  OutputFile(const std::string& path, const std::vector<std::string>& inputs, bool force,
             FileKind kind, const std::string& what = "output");
  ~OutputFile();
  OutputFile(OutputFile&& other) noexcept;
  OutputFile& operator=(OutputFile&&) = delete;
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;

  // The name the user gave (messages) and the file to write now.
  const std::string& path() const { return path_; }
  const std::string& temp_path() const { return temp_; }
  // fsync, then rename onto the final name (refusing a file that appeared
  // meanwhile unless forced), then fsync the folder. Throws on failure; the
  // temporary file is then removed and the old file is untouched.
  void commit();
  // As commit(), keeping the file it replaces as a backup beside it
  // ("NAME.bak-YYYYMMDDTHHMMSSZ", "-2", ... if taken); returns the backup's
  // path, or "" when there was no old file.
  std::string commit_keeping_backup();
  bool committed() const { return committed_; }

 private:
  void sync_temp() const;
  void rename_into_place(bool replace);

  std::string path_;    // as given
  std::string target_;  // what is renamed onto: path_, or a symlink's target
  std::string temp_;
  bool force_ = false;
  bool committed_ = false;
};

// Writes `text` into out.temp_path() (commit() is the caller's).
void write_text(const OutputFile& out, const std::string& text);

// Writes `text` through an OutputFile and commits it.
void write_text_output(const std::string& path, const std::string& text,
                       const std::vector<std::string>& inputs, bool force, FileKind kind,
                       const std::string& what = "output");

}  // namespace metrack::io
