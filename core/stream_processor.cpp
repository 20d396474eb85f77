#include "core/stream_processor.h"

#include <algorithm>
#include <cassert>
#include <cstring>

namespace metrack {

StreamProcessor::StreamProcessor(FramePipeline& pipeline, Callback on_frame)
    : pipeline_(pipeline),
      on_frame_(std::move(on_frame)),
      frame_(static_cast<std::size_t>(pipeline.frame_size()) * pipeline.input_channel_count()),
      result_(pipeline.make_result()),
      channels_(pipeline.input_channel_count()) {}

void StreamProcessor::push(std::span<const float> interleaved) {
  assert(interleaved.size() % channels_ == 0);
  const int frame = pipeline_.frame_size();
  std::size_t n = interleaved.size() / channels_;
  const float* src = interleaved.data();
  while (n > 0) {
    if (filled_ == 0 && n >= static_cast<std::size_t>(frame)) {
      // Whole frames straight from the caller's buffer: no copy.
      pipeline_.process_frame(src, result_);
      on_frame_(result_);
      src += static_cast<std::size_t>(frame) * channels_;
      n -= frame;
      continue;
    }
    const std::size_t take = std::min<std::size_t>(n, frame - filled_);
    std::memcpy(&frame_[static_cast<std::size_t>(filled_) * channels_], src,
                take * channels_ * sizeof(float));
    filled_ += static_cast<int>(take);
    src += take * channels_;
    n -= take;
    if (filled_ == frame) {
      pipeline_.process_frame(frame_.data(), result_);
      on_frame_(result_);
      filled_ = 0;
    }
  }
}

}  // namespace metrack
