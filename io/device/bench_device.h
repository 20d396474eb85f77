#pragma once
// The simulated Helmholtz-coil bench as a device (paper 2.2; the
// characterization workbench's default source): core/sim/characterization_sim
// rendered on a thread of its own, paced in real time or as fast as the sink
// takes it. Two input channels, 0 = ME element, 1 = reference magnetometer;
// the coil drive is simulated, so no output channel.
//
// Lifecycle: see io/device/device.h. open() takes the bench rig
// (bench_rig(): one "sensor" whose two elements are the ME and reference
// inputs) and checks that it asks for no more than these two channels.
#include <atomic>
#include <memory>
#include <optional>
#include <thread>

#include "core/sim/characterization_sim.h"
#include "io/device/device.h"

namespace metrack::io {

struct BenchDeviceOptions {
  sim::CharacterizationScenario scenario;
  bool real_time = true;
  int block_frames = 512;
  std::optional<double> duration_s;  // end of input after this much
};

class BenchDevice : public Device {
 public:
  explicit BenchDevice(BenchDeviceOptions options);
  ~BenchDevice() override;

  DeviceInfo info() const override;
  void open(const Rig& rig, DeviceSink& sink) override;
  void start() override;
  void stop() override;

  const sim::CharacterizationTruth& truth() const { return simulator_->truth(); }

 private:
  void run();

  BenchDeviceOptions options_;
  std::unique_ptr<sim::CharacterizationSim> simulator_;
  DeviceSink* sink_ = nullptr;
  std::thread thread_;
  std::atomic<bool> running_{false};
  std::int64_t delivered_ = 0;
};

// A rig for the bench's channels: no actuator, one sensor "bench" whose
// elements ME and REF sit on the given input channels (what the device
// checks the channel counts against), and optionally the Helmholtz coil's
// output channel left to the device options.
Rig bench_rig(int sensor_input_channel, int reference_input_channel,
              double sample_rate_hz = 48000.0);

}  // namespace metrack::io
