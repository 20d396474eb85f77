#pragma once
// Multichannel audio files through libsndfile
// (docs/user/formats/formats.md#raw-recordings-audio-files): WAV / WAVEX, RF64 / W64 for more than
// 4 GB, CAF, FLAC (at most 8 channels), float or PCM. Samples are exchanged interleaved, in units
// of full scale.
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
  // The next read starts at frame `frame` (0 <= frame <= frames); throws
  // naming the file otherwise.
  void seek(SampleIndex frame);

 private:
  struct Handle;
  std::unique_ptr<Handle> h_;
  std::string path_;
  AudioInfo info_;
  SampleIndex position_ = 0;
};

// The container an audio output gets, from the name the user gave it: .wav
// (float32; RF64 that stays plain WAV under 4 GB), .w64, .rf64, .caf (float32),
// .flac (24-bit PCM, at most 8 channels). Throws for another extension.
enum class AudioContainer { kWav, kW64, kRf64, kCaf, kFlac };
AudioContainer audio_container_for(const std::string& path);

class AudioWriter {
 public:
  // `path` is the file to write (an OutputFile's temporary name); the
  // container is given separately because that name has no extension.
  AudioWriter(const std::string& path, int channels, double sample_rate_hz,
              AudioContainer container = AudioContainer::kWav);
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

// The recording must match the rig: same sample rate, enough
// channels for every channel the rig names. Throws a message naming both.
void check_audio_matches_rig(const AudioInfo& info, const std::string& audio_path, const Rig& rig,
                             const std::string& rig_path);

// The recording must hold at least one estimate: the first window of L
// samples ends at the first frame boundary at or after L (2048 samples for the
// 40 ms window at 48 kHz and 512-sample frames). Throws naming the file.
void check_long_enough(const AudioInfo& info, const std::string& audio_path, const Rig& rig);

}  // namespace metrack::io
