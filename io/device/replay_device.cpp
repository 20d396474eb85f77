#include "io/device/replay_device.h"

#include <chrono>
#include <cmath>

#include "core/error.h"
#include "io/audio_file.h"
#include "io/thread_name.h"

namespace metrack::io {

ReplayDevice::ReplayDevice(const std::string& audio_path, ReplayOptions options)
    : name_("replay:" + audio_path),
      reader_(std::make_unique<AudioReader>(audio_path)),
      options_(options) {
  channels_ = reader_->info().channels;
  sample_rate_hz_ = reader_->info().sample_rate_hz;
  total_frames_ = reader_->info().frames;
  if (options_.first_sample > 0) reader_->seek(options_.first_sample);
  source_ = [this](float* b, SampleIndex n) { return reader_->read(b, n); };
}

ReplayDevice::ReplayDevice(std::string name, int channels, double sample_rate_hz,
                           SampleIndex total_frames, Source source, ReplayOptions options)
    : name_(std::move(name)),
      channels_(channels),
      sample_rate_hz_(sample_rate_hz),
      total_frames_(total_frames),
      source_(std::move(source)),
      options_(options) {}

ReplayDevice::~ReplayDevice() {
  stop();
}

void ReplayDevice::set_reference(ReferenceTrack track, const Rig& rig) {
  track_ = std::move(track);
  pair_nodes_.clear();
  for (const auto& a : rig.actuators)
    for (const auto& s : rig.sensors)
      pair_nodes_.emplace_back(track_.node_index(a.name), track_.node_index(s.name));
  has_reference_ = true;
}

DeviceInfo ReplayDevice::info() const {
  return {name_, channels_, 0, sample_rate_hz_, options_.real_time};
}

void ReplayDevice::open(const Rig& rig, DeviceSink& sink) {
  const AudioInfo i = recording_info();
  check_audio_matches_rig(i, name_, rig, "the rig");
  check_long_enough(i, name_, rig);
  sink_ = &sink;
}

void ReplayDevice::start() {
  if (!sink_) throw Error(name_ + ": start() before open()");
  if (running_.exchange(true)) return;
  if (thread_.joinable()) thread_.join();  // a stream that ended by itself
  thread_ = std::thread([this] { run(); });
}

void ReplayDevice::stop() {
  running_ = false;
  if (thread_.joinable()) thread_.join();
}

bool ReplayDevice::reference_distances_m(double t, std::vector<double>& out) const {
  if (!has_reference_) return false;
  out.resize(pair_nodes_.size());
  const std::vector<double> at{t};
  for (std::size_t p = 0; p < pair_nodes_.size(); ++p) {
    const auto [a, s] = pair_nodes_[p];
    out[p] = a < 0 || s < 0 ? std::nan("") : reference_distances(track_, a, s, at)[0];
  }
  return true;
}

void ReplayDevice::run() {
  name_this_thread("mt-replay");
  const int block = std::max(1, options_.block_frames);
  std::vector<float> buffer(static_cast<std::size_t>(block) * channels_);
  const auto t0 = std::chrono::steady_clock::now();
  std::int64_t delivered = 0;
  while (running_.load()) {
    SampleIndex n = 0;
    try {
      n = source_(buffer.data(), block);
    } catch (const std::exception& e) {
      sink_->on_stopped({StopReason::Kind::kDeviceFailed, e.what()});
      break;
    }
    if (n <= 0) {
      sink_->on_stopped({StopReason::Kind::kEndOfInput, name_ + ": end of the recording"});
      break;
    }
    if (!options_.real_time) sink_->wait_for_space(static_cast<int>(n));
    sink_->on_input(buffer.data(), static_cast<int>(n));
    delivered += n;
    if (options_.real_time)
      std::this_thread::sleep_until(
          t0 + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                   std::chrono::duration<double>(delivered / sample_rate_hz_)));
  }
  running_ = false;
}

}  // namespace metrack::io
