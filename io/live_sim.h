#pragma once
// The simulated rig run live, paced by the caller's clock: advance(seconds)
// renders that much audio, runs it through the frame engine and hands back
// the frame results. The first source metrack-studio offers (DESIGN 7). The
// real-time engine with its own threads comes with the device layer; this
// class keeps the GUI's side the same: it only sees FrameResults.
//
// Lifecycle: construct (builds simulator and pipeline) -> advance() from one
// thread. Not thread safe.
#include <functional>
#include <memory>
#include <vector>

#include "core/pipeline.h"
#include "core/sim/simulator.h"
#include "core/stream.h"

namespace metrack::io {

class LiveSimulation {
 public:
  explicit LiveSimulation(sim::SimulationConfig config);

  const Rig& rig() const { return simulator_.rig(); }
  sim::Simulator& simulator() { return simulator_; }
  // Renders and processes `seconds` of audio; on_frame gets each frame result.
  void advance(double seconds, const std::function<void(const FrameResult&)>& on_frame);
  double time_s() const;
  // True distance of a pair at time t (the simulator's optical reference).
  double reference_distance_m(int pair, double t_s) const;

 private:
  sim::Simulator simulator_;
  std::unique_ptr<FramePipeline> pipeline_;
  std::vector<float> buffer_;
  double owed_samples_ = 0.0;
};

}  // namespace metrack::io
