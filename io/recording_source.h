#pragma once
// A recording's raw samples, read in blocks any number of times: an audio file
// (libsndfile) or an HDF5 session's /raw/samples. What `process`,
// `characterize` and `export-audio` read, so a session recorded on hardware is
// as good an input as a WAV file.
//
// Lifecycle: construct (opens and checks the file; throws metrack::Error naming
// it) -> read() blocks in order -> rewind() to read again -> destructor closes.
#include <memory>
#include <string>

#include "core/rig.h"
#include "io/audio_file.h"

namespace metrack::io {

class SessionReader;

class RecordingSource {
 public:
  // Exactly one of the two paths; `purpose` completes "... nothing to <purpose>"
  // for a session without raw samples.
  RecordingSource(const std::string& audio_path, const std::string& session_path,
                  const std::string& purpose);
  ~RecordingSource();
  RecordingSource(const RecordingSource&) = delete;
  RecordingSource& operator=(const RecordingSource&) = delete;

  const AudioInfo& info() const { return info_; }
  const std::string& origin() const { return origin_; }  // the file's path
  bool is_session() const { return session_ != nullptr; }
  // The session's own rig (its /rig_json) and calibration text; throws / empty
  // for an audio file.
  Rig session_rig() const;
  std::string session_calibration_json() const;

  // Up to `frames` interleaved frames; 0 at the end.
  SampleIndex read(float* interleaved, SampleIndex frames);
  void rewind();

 private:
  std::unique_ptr<AudioReader> audio_;
  std::unique_ptr<SessionReader> session_;
  AudioInfo info_;
  std::string origin_;
  std::int64_t next_ = 0;
};

}  // namespace metrack::io
