#pragma once
// Small, explicit helpers that run the simulator through the pipeline.
#include <functional>
#include <vector>

#include "core/pipeline.h"
#include "core/sim/simulator.h"

namespace metrack::test {

inline sim::SimulationConfig sim_config(sim::Scenario scenario, const std::string& imperfections,
                                        std::uint64_t seed = 1, double speed = 1.0) {
  sim::SimulationConfig c;
  c.motion.scenario = scenario;
  c.motion.seed = seed;
  c.motion.speed_m_per_s = speed;
  c.rig_seed = 1;
  c.imperfections = sim::Imperfections::preset(imperfections);
  return c;
}

// Renders `frames` frames and runs them through a pipeline built on the
// simulator's nominal rig; calls on_frame for every frame.
inline void run_sim(sim::Simulator& simulator, FramePipeline& pipeline, int frames,
                    const std::function<void(const FrameResult&)>& on_frame) {
  const int n = simulator.rig().frame_size;
  std::vector<float> buffer(static_cast<std::size_t>(n) * simulator.channel_count());
  FrameResult result = pipeline.make_result();
  for (int f = 0; f < frames; ++f) {
    simulator.render(buffer.data(), n);
    pipeline.process_frame(buffer.data(), result);
    on_frame(result);
  }
}

inline PipelineOptions options_for(const sim::Simulator& s) {
  PipelineOptions o;
  o.input_channel_count = s.channel_count();
  return o;
}

}  // namespace metrack::test
