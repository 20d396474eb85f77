#pragma once
// A recording's raw samples, read in blocks any number of times: an audio file
// (libsndfile), an HDF5 acquisition session's /raw/samples, or a
// characterization session's (2 channels: 0 = ME element, 1 = reference;
// recognized by its format attribute). What `process`, `characterize` and
// `export-audio` read, so a session recorded on hardware is as good an input
// as a WAV file.
//
// Lifecycle: construct (opens and checks the file; throws metrack::Error naming
// it) -> read() blocks in order -> rewind() to read again -> destructor closes.
#include <memory>
#include <optional>
#include <string>

#include "core/rig.h"
#include "io/audio_file.h"
#include "io/session_h5/session_types.h"

namespace metrack::io {

class SessionReader;
class CharacterizationSessionReader;
struct CharacterizationSetup;

class RawSampleReader {
 public:
  // Exactly one of the two paths; `purpose` completes "... nothing to <purpose>"
  // for a session without raw samples.
  RawSampleReader(const std::string& audio_path, const std::string& session_path,
                  const std::string& purpose);
  ~RawSampleReader();
  RawSampleReader(const RawSampleReader&) = delete;
  RawSampleReader& operator=(const RawSampleReader&) = delete;

  const AudioInfo& info() const { return info_; }
  const std::string& origin() const { return origin_; }  // the file's path
  // An acquisition session (metrack-session/1).
  bool is_session() const { return session_ != nullptr; }
  bool is_characterization_session() const { return characterization_ != nullptr; }
  // The acquisition session's own rig (its /rig_json) and calibration text;
  // throws / empty for an audio file or a characterization session.
  Rig session_rig() const;
  // A characterization session's setup; throws for other inputs.
  const CharacterizationSetup& characterization_setup() const;
  std::string session_calibration_json() const;
  // The acquisition session's estimator ("paper" or "precise"); empty for
  // other inputs.
  std::string session_estimator() const;
  // What drove the coils in an acquisition session (/stimulus); empty for
  // other inputs and for sessions written before metrack 0.3.
  std::optional<SessionStimulus> session_stimulus() const;

  // Up to `frames` interleaved frames; 0 at the end.
  SampleIndex read(float* interleaved, SampleIndex frames);
  void rewind();
  // The next read starts at sample `frame` (a seek, `process --from`).
  void seek(SampleIndex frame);

 private:
  std::unique_ptr<AudioReader> audio_;
  std::unique_ptr<SessionReader> session_;
  std::unique_ptr<CharacterizationSessionReader> characterization_;
  AudioInfo info_;
  std::string origin_;
  Rig rig_;  // an acquisition session's, checked at construction
  std::int64_t next_ = 0;
};

}  // namespace metrack::io
