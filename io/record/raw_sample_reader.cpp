#include "io/record/raw_sample_reader.h"

#include "core/error.h"
#include "io/record/session_replay.h"
#include "io/session_h5/characterization_session.h"
#include "io/session_h5/session_reader.h"

namespace metrack::io {

RawSampleReader::RawSampleReader(const std::string& audio_path, const std::string& session_path,
                                 const std::string& purpose) {
  if (!audio_path.empty() && !session_path.empty())
    throw Error(purpose + ": give --audio or --session, not both");
  if (audio_path.empty() && session_path.empty())
    throw Error(purpose + ": give --audio (a recording) or --session (an HDF5 session)");
  if (!audio_path.empty()) {
    audio_ = std::make_unique<AudioReader>(audio_path);
    info_ = audio_->info();
    origin_ = audio_path;
    return;
  }
  origin_ = session_path;
  if (io::is_characterization_session(session_path)) {
    characterization_ = std::make_unique<CharacterizationSessionReader>(session_path);
    if (characterization_->frames() == 0)
      throw Error(session_path + ": the characterization session holds no samples, nothing to " +
                  purpose);
    info_.channels = 2;
    info_.sample_rate_hz = characterization_->setup().sample_rate_hz;
    info_.frames = characterization_->frames();
    info_.format = "HDF5 characterization session (float32)";
    return;
  }
  session_ = std::make_unique<SessionReader>(session_path);
  // The one session check (session_replay.h) before any sample is read.
  rig_ = io::session_rig(*session_);
  require_raw_samples(*session_, purpose);
  info_.channels = session_->layout().input_channels;
  info_.sample_rate_hz = session_->layout().sample_rate_hz;
  info_.frames = session_->raw_frame_count();
  info_.format = "HDF5 session (float32)";
  origin_ = session_path;
}

RawSampleReader::~RawSampleReader() = default;

Rig RawSampleReader::session_rig() const {
  if (characterization_)
    throw Error(origin_ + ": a characterization session carries no rig (give --rig)");
  if (!session_) throw Error(origin_ + ": an audio file carries no rig (give --rig)");
  return rig_;
}

std::string RawSampleReader::session_calibration_json() const {
  return session_ ? session_->layout().calibration_json : std::string();
}

std::string RawSampleReader::session_estimator() const {
  return session_ ? session_->layout().estimator : std::string();
}

std::optional<SessionStimulus> RawSampleReader::session_stimulus() const {
  return session_ ? session_->layout().stimulus : std::nullopt;
}

const CharacterizationSetup& RawSampleReader::characterization_setup() const {
  if (!characterization_) throw Error(origin_ + ": not a characterization session");
  return characterization_->setup();
}

SampleIndex RawSampleReader::read(float* interleaved, SampleIndex frames) {
  if (audio_) return audio_->read(interleaved, frames);
  const std::int64_t got = characterization_
                               ? characterization_->read_raw(next_, frames, interleaved)
                               : session_->read_raw(next_, frames, interleaved);
  next_ += got;
  return got;
}

void RawSampleReader::seek(SampleIndex frame) {
  if (frame < 0 || frame > info_.frames)
    throw Error(origin_ + ": cannot seek to sample " + std::to_string(frame) + " of " +
                std::to_string(info_.frames));
  if (audio_) audio_->seek(frame);
  next_ = frame;
}

void RawSampleReader::rewind() {
  if (audio_) audio_->rewind();
  next_ = 0;
}

}  // namespace metrack::io
