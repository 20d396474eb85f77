#pragma once
// Multichannel audio files through libsndfile (DESIGN 5, raw recording): WAV /
// WAVEX, RF64 / W64 for more than 4 GB, CAF, FLAC (at most 8 channels), float
// or PCM. Samples are exchanged interleaved, in units of full scale.
//
// Lifecycle: AudioReader opens in its constructor (throws on a file it cannot
// use) and closes in its destructor; read() streams frames in order.
// AudioWriter likewise; close() finalizes the header (also done by the
// destructor, which cannot report errors: call close()).
#include <cstdint>
#include <memory>
#include <string>

#include "core/rig.h"
#include "core/units.h"

namespace metrack::io {

struct AudioInfo {
  double sample_rate_hz = 0.0;
  int channels = 0;
  SampleIndex frames = 0;
  std::string format;  // e.g. "WAV (float32)"
};

class AudioReader {
 public:
  explicit AudioReader(const std::string& path);
  ~AudioReader();
  AudioReader(const AudioReader&) = delete;
  AudioReader& operator=(const AudioReader&) = delete;

  const AudioInfo& info() const { return info_; }
  const std::string& path() const { return path_; }
  // Reads up to `frames` frames; returns how many were read (0 at the end).
  // Throws if the file ends before the length its header promised.
  SampleIndex read(float* interleaved, SampleIndex frames);
  void rewind();

 private:
  struct Handle;
  std::unique_ptr<Handle> h_;
  std::string path_;
  AudioInfo info_;
  SampleIndex position_ = 0;
};

class AudioWriter {
 public:
  // Float32; RF64 that downgrades itself to plain WAV(EX) when under 4 GB.
  AudioWriter(const std::string& path, int channels, double sample_rate_hz);
  ~AudioWriter();
  AudioWriter(const AudioWriter&) = delete;
  AudioWriter& operator=(const AudioWriter&) = delete;

  void write(const float* interleaved, SampleIndex frames);
  void close();

 private:
  struct Handle;
  std::unique_ptr<Handle> h_;
  std::string path_;
  int channels_;
};

// The recording must match the rig (DESIGN 5): same sample rate, enough
// channels for every channel the rig names. Throws a message naming both.
void check_audio_matches_rig(const AudioInfo& info, const std::string& audio_path, const Rig& rig,
                             const std::string& rig_path);

}  // namespace metrack::io
