#include "io/device/bench_device.h"

#include <algorithm>
#include <chrono>
#include <vector>

#include "core/error.h"

namespace metrack::io {

BenchDevice::BenchDevice(BenchDeviceOptions options)
    : options_(std::move(options)),
      simulator_(std::make_unique<sim::CharacterizationSim>(options_.scenario)) {}

BenchDevice::~BenchDevice() {
  stop();
}

DeviceInfo BenchDevice::info() const {
  DeviceInfo i;
  i.name = "bench:sim";
  i.input_channels = sim::CharacterizationSim::kChannels;
  i.output_channels = 0;
  i.sample_rate_hz = options_.scenario.sample_rate_hz;
  i.real_time = options_.real_time;
  return i;
}

void BenchDevice::open(const Rig& rig, DeviceSink& sink) {
  if (rig.required_input_channels() > sim::CharacterizationSim::kChannels)
    throw Error("bench:sim: the setup needs input channel " +
                std::to_string(rig.required_input_channels() - 1) +
                ", the simulated bench has channels 0 (ME element) and 1 (reference)");
  if (rig.sample_rate_hz != options_.scenario.sample_rate_hz)
    throw Error("bench:sim: the setup runs at " + std::to_string(rig.sample_rate_hz) +
                " Hz, the simulated bench at " + std::to_string(options_.scenario.sample_rate_hz) +
                " Hz");
  sink_ = &sink;
}

void BenchDevice::start() {
  if (!sink_) throw Error("bench:sim: start() before open()");
  if (running_.exchange(true)) return;
  if (thread_.joinable()) thread_.join();
  thread_ = std::thread([this] { run(); });
}

void BenchDevice::stop() {
  running_ = false;
  if (thread_.joinable()) thread_.join();
}

void BenchDevice::run() {
  const int block = std::max(1, options_.block_frames);
  const double fs = options_.scenario.sample_rate_hz;
  std::vector<float> buffer(static_cast<std::size_t>(block) * sim::CharacterizationSim::kChannels);
  const auto t0 = std::chrono::steady_clock::now();
  const std::int64_t start_frame = delivered_;
  const std::int64_t limit =
      options_.duration_s ? start_frame + static_cast<std::int64_t>(*options_.duration_s * fs) : -1;
  while (running_.load()) {
    int n = block;
    if (limit >= 0) n = static_cast<int>(std::min<std::int64_t>(block, limit - delivered_));
    if (n <= 0) {
      sink_->on_stopped({StopReason::Kind::kEndOfInput, "bench:sim: end of the simulated sweep"});
      break;
    }
    simulator_->render(buffer.data(), static_cast<std::size_t>(n));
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

Rig bench_rig(int sensor_input_channel, int reference_input_channel, double sample_rate_hz) {
  Rig rig;
  rig.sample_rate_hz = sample_rate_hz;
  SensorNode node;
  node.name = "bench";
  Element me;
  me.input_channel = sensor_input_channel;
  Element reference;
  reference.input_channel = reference_input_channel;
  node.elements = {me, reference};
  rig.sensors.push_back(node);
  return rig;
}

}  // namespace metrack::io
