#pragma once
// The simulated rig as a device (docs/dev/architecture.md#simulated-rig: the default source). Its
// own thread renders blocks and delivers them paced in real time, or as fast as the
// engine takes them. Knows the truth, so it gives reference distances.
// Fault injection for the finalization tests: fail after N frames.
//
// Lifecycle: see io/device/device.h. set_coil_current_scale() may be called
// from any thread while running (applied before the next block).
#include <array>
#include <atomic>
#include <memory>
#include <optional>
#include <thread>

#include "core/sim/simulator.h"
#include "io/device/device.h"

namespace metrack::io {

struct SimDeviceOptions {
  sim::SimulationConfig simulation;
  bool real_time = true;
  int block_frames = 512;                  // frames per callback
  std::optional<double> duration_s;        // end of input after this much audio
  std::optional<std::int64_t> fail_after;  // device failure after this many samples (per channel)
};

class SimDevice : public Device {
 public:
  explicit SimDevice(SimDeviceOptions options);
  ~SimDevice() override;

  DeviceInfo info() const override;
  void open(const Rig& rig, DeviceSink& sink) override;
  void start() override;
  void stop() override;
  bool reference_distances_m(double t_s, std::vector<double>& out) const override;

  void set_coil_current_scale(int coil, double scale);
  const Rig& rig() const;  // the simulator's nominal rig

 private:
  void run();

  SimDeviceOptions options_;
  std::unique_ptr<sim::Simulator> simulator_;
  sim::MotionModel motion_;  // a copy for the truth, read from the worker thread
  DeviceSink* sink_ = nullptr;
  std::thread thread_;
  std::atomic<bool> running_{false};
  std::array<std::atomic<double>, 16> coil_scale_;
  std::int64_t delivered_ = 0;
  // Simulated time at the current session's first sample: a restarted stream
  // continues the simulation, the engine's time starts at 0 again.
  std::atomic<double> session_offset_s_{0.0};
};

}  // namespace metrack::io
