#include "io/device/sim_device.h"

#include <chrono>
#include <vector>

#include "core/error.h"
#include "io/thread_name.h"

namespace metrack::io {

SimDevice::SimDevice(SimDeviceOptions options)
    : options_(std::move(options)),
      simulator_(std::make_unique<sim::Simulator>(options_.simulation)),
      motion_(options_.simulation.motion) {
  for (auto& s : coil_scale_) s = 1.0;
}

SimDevice::~SimDevice() {
  stop();
}

const Rig& SimDevice::rig() const {
  return simulator_->rig();
}

DeviceInfo SimDevice::info() const {
  DeviceInfo i;
  i.name = "sim";
  i.input_channels = simulator_->channel_count();
  i.output_channels = simulator_->rig().required_output_channels();
  i.sample_rate_hz = simulator_->rig().sample_rate_hz;
  i.real_time = options_.real_time;
  return i;
}

void SimDevice::open(const Rig& rig, DeviceSink& sink) {
  // The engine's rig must be the one being simulated (same channels and
  // carriers): anything else would demodulate garbage.
  const Rig& mine = simulator_->rig();
  if (rig.required_input_channels() > simulator_->channel_count())
    throw Error("sim: the rig needs " + std::to_string(rig.required_input_channels()) +
                " input channels, the simulated rig has " +
                std::to_string(simulator_->channel_count()));
  if (rig.sample_rate_hz != mine.sample_rate_hz)
    throw Error("sim: the rig runs at " + std::to_string(rig.sample_rate_hz) +
                " Hz, the simulated rig at " + std::to_string(mine.sample_rate_hz) + " Hz");
  sink_ = &sink;
}

void SimDevice::start() {
  if (!sink_) throw Error("sim: start() before open()");
  if (running_.exchange(true)) return;
  if (thread_.joinable()) thread_.join();  // a stream that ended by itself
  session_offset_s_ = static_cast<double>(delivered_) / simulator_->rig().sample_rate_hz;
  thread_ = std::thread([this] { run(); });
}

void SimDevice::stop() {
  running_ = false;
  if (thread_.joinable()) thread_.join();
}

void SimDevice::set_coil_current_scale(int coil, double scale) {
  coil_scale_.at(static_cast<std::size_t>(coil)) = scale;
}

bool SimDevice::reference_distances_m(double t, std::vector<double>& out) const {
  std::vector<sim::NodePose> act, sen;  // the worker's thread, not the audio path
  motion_.poses(t + session_offset_s_.load(), act, sen);
  const Rig& rig = simulator_->rig();
  const std::size_t sensors = rig.sensors.size();
  out.resize(rig.actuators.size() * sensors);
  for (std::size_t a = 0; a < rig.actuators.size(); ++a)
    for (std::size_t s = 0; s < sensors; ++s)
      out[a * sensors + s] = (sen[s].position_m - act[a].position_m).norm();
  return true;
}

void SimDevice::run() {
  name_this_thread("mt-sim-device");
  const int block = std::max(1, options_.block_frames);
  const int ch = simulator_->channel_count();
  const double fs = simulator_->rig().sample_rate_hz;
  std::vector<float> buffer(static_cast<std::size_t>(block) * ch);
  const auto t0 = std::chrono::steady_clock::now();
  const std::int64_t start_frame = delivered_;
  const std::int64_t limit =
      options_.duration_s ? static_cast<std::int64_t>(*options_.duration_s * fs) : -1;
  while (running_.load()) {
    for (int j = 0; j < simulator_->rig().coil_count() && j < 16; ++j)
      simulator_->set_coil_current_scale(j, coil_scale_[static_cast<std::size_t>(j)].load());
    int n = block;
    if (limit >= 0) n = static_cast<int>(std::min<std::int64_t>(block, limit - delivered_));
    if (n <= 0) {
      sink_->on_stopped({StopReason::Kind::kEndOfInput, "sim: end of the simulated recording"});
      break;
    }
    if (options_.fail_after && delivered_ >= *options_.fail_after) {
      sink_->on_stopped(
          {StopReason::Kind::kDeviceFailed,
           "sim: device failed (injected after " + std::to_string(delivered_) + " samples)"});
      break;
    }
    simulator_->render(buffer.data(), n);
    if (!options_.real_time) sink_->wait_for_space(n);
    sink_->on_input(buffer.data(), n);
    delivered_ += n;
    if (options_.real_time) {
      const auto due = t0 + std::chrono::duration<double>((delivered_ - start_frame) / fs);
      std::this_thread::sleep_until(
          std::chrono::time_point_cast<std::chrono::steady_clock::duration>(due));
    }
  }
  running_ = false;
}

}  // namespace metrack::io
