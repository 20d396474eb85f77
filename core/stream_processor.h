#pragma once
// StreamProcessor: push any number of interleaved samples, get a callback per
// completed frame (docs/dev/architecture.md#time-base). Holds at most one partial frame: constant
// memory whatever the duration. A trailing partial frame never produces an
// estimate. Not thread safe.
#include <functional>
#include <span>
#include <vector>

#include "core/pipeline.h"

namespace metrack {

class StreamProcessor {
 public:
  using Callback = std::function<void(const FrameResult&)>;

  StreamProcessor(FramePipeline& pipeline, Callback on_frame);

  // samples.size() must be a multiple of the channel count.
  void push(std::span<const float> interleaved);

  // Samples waiting for the rest of their frame.
  int pending_samples() const { return filled_; }

 private:
  FramePipeline& pipeline_;
  Callback on_frame_;
  std::vector<float> frame_;
  FrameResult result_;
  int channels_;
  int filled_ = 0;  // samples per channel in frame_
};

}  // namespace metrack
