#include "io/live_sim.h"

#include <cmath>

namespace metrack::io {

LiveSimulation::LiveSimulation(sim::SimulationConfig config) : simulator_(std::move(config)) {
  PipelineOptions options;
  options.input_channel_count = simulator_.channel_count();
  pipeline_ = std::make_unique<FramePipeline>(simulator_.rig(), options);
}

void LiveSimulation::advance(double seconds, const std::function<void(const FrameResult&)>& on_frame) {
  const int frame = simulator_.rig().frame_size;
  owed_samples_ += seconds * simulator_.rig().sample_rate_hz;
  const int frames = static_cast<int>(owed_samples_ / frame);
  owed_samples_ -= static_cast<double>(frames) * frame;
  buffer_.resize(static_cast<std::size_t>(frame) * simulator_.channel_count());
  FrameResult result = pipeline_->make_result();
  for (int f = 0; f < frames; ++f) {
    simulator_.render(buffer_.data(), frame);
    pipeline_->process_frame(buffer_.data(), result);
    on_frame(result);
  }
}

double LiveSimulation::time_s() const {
  return static_cast<double>(pipeline_->samples_processed()) / simulator_.rig().sample_rate_hz;
}

double LiveSimulation::reference_distance_m(int pair, double t_s) const {
  const int sensors = static_cast<int>(simulator_.rig().sensors.size());
  return simulator_.true_distance_m(pair / sensors, pair % sensors, t_s);
}

}  // namespace metrack::io
