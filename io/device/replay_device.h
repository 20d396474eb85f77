#pragma once
// Replay of a recording as a device: an audio file (libsndfile) or any
// source of interleaved frames (a session's raw samples), at 1x or as fast as
// the engine takes it. The end of the recording ends the stream
// (StopReason::kEndOfInput).
//
// Lifecycle: see io/device/device.h.
#include <atomic>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "core/reference.h"
#include "core/units.h"
#include "io/audio_file.h"
#include "io/device/device.h"

namespace metrack::io {

struct ReplayOptions {
  bool real_time = false;
  int block_frames = 512;
  // Start part-way into the recording (a seek): the first sample delivered is
  // this one. The engine's pipeline must be told (PipelineOptions::first_sample).
  SampleIndex first_sample = 0;
};

class ReplayDevice : public Device {
 public:
  using Source = std::function<SampleIndex(float* interleaved, SampleIndex frames)>;
  // An audio file.
  ReplayDevice(const std::string& audio_path, ReplayOptions options);
  // Any source of `total_frames` frames with the given shape (e.g. a
  // session's raw samples).
  ReplayDevice(std::string name, int channels, double sample_rate_hz, SampleIndex total_frames,
               Source source, ReplayOptions options);
  ~ReplayDevice() override;

  // Reference distances for the GUI and the recording (optical reference).
  void set_reference(ReferenceTrack track, const Rig& rig);

  DeviceInfo info() const override;
  SampleIndex total_frames() const { return total_frames_; }
  SampleIndex first_sample() const { return options_.first_sample; }
  // Channels, rate and length of what is replayed, as a file would give them.
  AudioInfo recording_info() const { return {sample_rate_hz_, channels_, total_frames_, ""}; }
  void open(const Rig& rig, DeviceSink& sink) override;
  void start() override;
  void stop() override;
  bool reference_distances_m(double t_s, std::vector<double>& out) const override;

 private:
  void run();

  std::string name_;
  int channels_ = 0;
  double sample_rate_hz_ = 0;
  SampleIndex total_frames_ = 0;
  std::unique_ptr<AudioReader> reader_;
  Source source_;
  ReplayOptions options_;
  DeviceSink* sink_ = nullptr;
  std::thread thread_;
  std::atomic<bool> running_{false};
  bool has_reference_ = false;
  ReferenceTrack track_;
  std::vector<std::pair<int, int>> pair_nodes_;
};

}  // namespace metrack::io
