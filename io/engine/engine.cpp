#include "io/engine/engine.h"

#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>

#include "core/error.h"
#include "core/frame_time.h"
#include "io/thread_name.h"

namespace metrack::io {

namespace {
std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}
constexpr std::size_t kLatencyHistory = 4096;
constexpr auto kWorkerWait = std::chrono::microseconds(2000);
constexpr auto kWriterWait = std::chrono::microseconds(50000);
}  // namespace

Engine::Engine(const Rig& rig, EngineOptions options) : rig_(rig), options_(std::move(options)) {
  validate_rig(rig_);
  frame_size_ = rig_.frame_size;
}

Engine::~Engine() {
  stop();
}

void Engine::start(Device& device, RecordTarget* record) {
  std::lock_guard lock(control_);
  if (state_.load() == EngineState::kRunning) throw Error("engine: already running");
  // Threads of a previous session that stopped by itself.
  if (worker_.joinable()) worker_.join();
  if (writer_.joinable()) writer_.join();
  if (watchdog_.joinable()) watchdog_.join();
  device_ = &device;
  record_ = record;
  device.open(rig_, *this);  // throws on a channel or rate mismatch
  channels_ = device.info().input_channels;
  if (channels_ < rig_.required_input_channels())
    throw Error(device.info().name + ": " + std::to_string(channels_) +
                " input channels, the rig needs " + std::to_string(rig_.required_input_channels()));

  PipelineOptions popt = options_.pipeline;
  popt.input_channel_count = channels_;
  if (options_.precise) {
    popt.amplitude_slopes = true;  // the precise estimator's ratios
    popt.weighted_pose = true;     // and its pose: the noise-weighted fit of each frame
  }
  pipeline_ = std::make_unique<FramePipeline>(rig_, popt);
  precise_.reset();
  int hold = 0;
  if (options_.precise) {
    precise_ = std::make_unique<estimator::LivePrecise>(
        rig_.pair_count(),
        estimator::live_smoothing(rig_.sample_rate_hz / static_cast<double>(frame_size_)));
    hold = precise_->delay_frames() + 1;
  }
  held_.assign(static_cast<std::size_t>(hold), -1);
  held_first_ = held_count_ = 0;
  // Held slots are not free: keep room for the device beside them.
  const int n = std::max(options_.pool_frames, 8 + hold);
  slots_.assign(static_cast<std::size_t>(n), Slot{});
  for (auto& s : slots_) {
    s.raw.assign(static_cast<std::size_t>(frame_size_) * channels_, 0.0f);
    s.result = pipeline_->make_result();
    s.reference_m.assign(static_cast<std::size_t>(rig_.pair_count()), std::nan(""));
  }
  nan_frame_.assign(static_cast<std::size_t>(frame_size_) * channels_,
                    std::numeric_limits<float>::quiet_NaN());
  scratch_ = pipeline_->make_result();
  gap_result_ = pipeline_->make_result();
  trailing_gap_ = 0;
  free_ = moodycamel::ReaderWriterQueue<int>(n);
  recorded_ = moodycamel::ReaderWriterQueue<int>(n);
  filled_ = moodycamel::BlockingReaderWriterQueue<int>(n);
  to_record_ = moodycamel::BlockingReaderWriterQueue<int>(n);
  for (int i = 0; i < n; ++i) free_.enqueue(i);
  const int pub = std::max(options_.published_results, 2);
  published_.assign(static_cast<std::size_t>(pub), pipeline_->make_result());
  published_reference_.assign(static_cast<std::size_t>(pub),
                              std::vector<double>(static_cast<std::size_t>(rig_.pair_count())));
  published_free_ = moodycamel::ReaderWriterQueue<int>(pub);
  published_ready_ = moodycamel::ReaderWriterQueue<int>(pub);
  for (int i = 0; i < pub; ++i) published_free_.enqueue(i);
  const int tap = std::max(options_.raw_tap_frames, 0);
  tap_.assign(static_cast<std::size_t>(tap),
              std::vector<float>(static_cast<std::size_t>(frame_size_) * channels_, 0.0f));
  tap_free_ = moodycamel::ReaderWriterQueue<int>(std::max(tap, 1));
  tap_ready_ = moodycamel::ReaderWriterQueue<int>(std::max(tap, 1));
  for (int i = 0; i < tap; ++i) tap_free_.enqueue(i);
  raw_tap_dropped_ = 0;
  latency_ring_.assign(kLatencyHistory, 0.0);
  latency_next_ = 0;

  current_ = -1;
  filled_frames_ = 0;
  next_sequence_ = 0;
  expected_sequence_ = 0;
  frames_in_ = frames_processed_ = overruns_ = results_dropped_ = frames_recorded_ = 0;
  stopping_ = false;
  device_ended_ = false;
  device_failed_ = false;
  record_failed_ = false;
  worker_done_ = false;
  finishing_ = false;
  limit_reached_ = false;
  status_ = {EngineState::kRunning, ""};
  {
    std::lock_guard r(reason_mutex_);
    end_reason_ = "completed";
    end_reason_set_ = false;
  }
  state_ = EngineState::kRunning;
  worker_ = std::thread([this] { worker_loop(); });
  writer_ = std::thread([this] { writer_loop(); });
  try {
    device.start();
  } catch (...) {
    stopping_ = true;
    worker_.join();
    writer_.join();
    state_ = EngineState::kStopped;
    throw;
  }
}

void Engine::set_end_reason(const std::string& r, bool only_first) {
  std::lock_guard lock(reason_mutex_);
  if (only_first && end_reason_set_) return;
  end_reason_ = r;
  end_reason_set_ = true;
}

std::string Engine::end_reason() const {
  std::lock_guard lock(reason_mutex_);
  return end_reason_;
}

void Engine::finish(EngineState final_state, const std::string& message) {
  std::unique_lock lock(control_);
  if (state_.load() != EngineState::kRunning) return;
  if (finishing_.exchange(true)) {  // someone else is tearing down: wait for it
    stopped_cv_.wait(lock, [this] { return state_.load() != EngineState::kRunning; });
    return;
  }
  if (device_) device_->stop();  // no callback runs after this returns
  if (!message.empty()) set_end_reason(message);
  stopping_ = true;
  lock.unlock();
  if (worker_.joinable() && worker_.get_id() != std::this_thread::get_id()) worker_.join();
  if (writer_.joinable() && writer_.get_id() != std::this_thread::get_id()) writer_.join();
  lock.lock();
  status_ = {final_state, message};
  state_ = final_state;
  stopped_cv_.notify_all();
}

void Engine::stop() {
  finish(EngineState::kStopped, "");
  std::lock_guard lock(control_);
  if (watchdog_.joinable() && watchdog_.get_id() != std::this_thread::get_id()) watchdog_.join();
}

bool Engine::wait_stopped(std::chrono::milliseconds timeout) {
  std::unique_lock lock(control_);
  return stopped_cv_.wait_for(lock, timeout,
                              [this] { return state_.load() != EngineState::kRunning; });
}

// ---- device thread ---------------------------------------------------------

void Engine::on_input(const float* in, int frames) {
  const std::size_t ch = static_cast<std::size_t>(channels_);
  while (frames > 0) {
    if (options_.max_frames > 0 &&
        next_sequence_.load(std::memory_order_relaxed) >= options_.max_frames) {
      limit_reached_.store(true, std::memory_order_release);  // the worker ends the session
      return;
    }
    if (current_ < 0) {
      int slot;
      if (!free_.try_dequeue(slot)) {
        // No free slot: drop up to the next frame boundary; the worker puts a
        // NaN frame in its place (sequence numbers tell it where).
        const int take = std::min(frames, frame_size_ - filled_frames_);
        filled_frames_ += take;
        in += static_cast<std::size_t>(take) * ch;
        frames -= take;
        if (filled_frames_ == frame_size_) {
          filled_frames_ = 0;
          ++next_sequence_;
          overruns_.fetch_add(1, std::memory_order_relaxed);
          frames_in_.fetch_add(1, std::memory_order_relaxed);
        }
        continue;
      }
      current_ = slot;
      if (filled_frames_ > 0) {  // the frame began while no slot was free
        std::memset(slots_[slot].raw.data(), 0xff,
                    static_cast<std::size_t>(filled_frames_) * ch * sizeof(float));
      }
    }
    Slot& s = slots_[static_cast<std::size_t>(current_)];
    const int take = std::min(frames, frame_size_ - filled_frames_);
    std::memcpy(&s.raw[static_cast<std::size_t>(filled_frames_) * ch], in,
                static_cast<std::size_t>(take) * ch * sizeof(float));
    filled_frames_ += take;
    in += static_cast<std::size_t>(take) * ch;
    frames -= take;
    if (filled_frames_ == frame_size_) {
      s.sequence = next_sequence_++;
      s.arrived_ns = now_ns();
      filled_.enqueue(current_);  // capacity = pool size: never allocates
      current_ = -1;
      filled_frames_ = 0;
      frames_in_.fetch_add(1, std::memory_order_relaxed);
    }
  }
}

void Engine::on_stopped(const StopReason& reason) {
  // Once per session, from the device thread, outside its real-time path.
  set_end_reason(reason.kind == StopReason::Kind::kEndOfInput ? "end of input" : reason.message,
                 true);
  device_failed_ = reason.kind == StopReason::Kind::kDeviceFailed;
  device_ended_ = true;
}

void Engine::wait_for_space(int frames) {
  const std::size_t need = static_cast<std::size_t>(frames / std::max(frame_size_, 1) + 2);
  while (free_.size_approx() < need && !stopping_.load())
    std::this_thread::sleep_for(std::chrono::microseconds(200));
}

// ---- worker ----------------------------------------------------------------

void Engine::process_slot(int index) {
  Slot& s = slots_[static_cast<std::size_t>(index)];
  // Frames the device thread had to drop: NaN stand-ins keep the sample
  // index, so every later phase and time stamp is exact.
  s.gap_before = 0;
  while (expected_sequence_ < s.sequence) {
    pipeline_->process_frame(nan_frame_.data(), scratch_);
    ++expected_sequence_;
    ++s.gap_before;
    frames_processed_.fetch_add(1, std::memory_order_relaxed);
    if (precise_) push_precise(-1);
  }
  pipeline_->process_frame(s.raw.data(), s.result);
  ++expected_sequence_;
  if (!device_->reference_distances_m(s.result.time_s, s.reference_m))
    std::fill(s.reference_m.begin(), s.reference_m.end(), std::nan(""));
  const double latency_us = static_cast<double>(now_ns() - s.arrived_ns) / 1000.0;
  last_latency_us_.store(latency_us, std::memory_order_relaxed);
  {
    std::lock_guard lock(latency_mutex_);
    latency_ring_[latency_next_++ % kLatencyHistory] = latency_us;
  }
  newest_time_s_.store(s.result.time_s, std::memory_order_relaxed);
  frames_processed_.fetch_add(1, std::memory_order_relaxed);
  if (!tap_.empty()) tap_raw(s);
  if (precise_)
    push_precise(index);
  else
    deliver(index);
}

void Engine::push_precise(int index) {
  if (index >= 0) {
    precise_->push(slots_[static_cast<std::size_t>(index)].result);
    held_[(held_first_ + held_count_) % held_.size()] = index;
    ++held_count_;  // at most delay + 1: the oldest leaves below
  } else {
    precise_->push_gap();
  }
  // Slots are held in frame order, and stand-ins are never held: the oldest
  // held slot is the frame whose smoothing is now complete, if any is.
  if (held_count_ == 0) return;
  const int oldest = held_[held_first_];
  Slot& s = slots_[static_cast<std::size_t>(oldest)];
  if (s.sequence != precise_->centre()) return;
  precise_->apply(*pipeline_, s.result);
  held_first_ = (held_first_ + 1) % held_.size();
  --held_count_;
  deliver(oldest);
}

void Engine::deliver(int index) {
  Slot& s = slots_[static_cast<std::size_t>(index)];
  int k;
  if (published_free_.try_dequeue(k)) {
    published_[static_cast<std::size_t>(k)] = s.result;  // same shapes: no allocation
    published_reference_[static_cast<std::size_t>(k)] = s.reference_m;
    published_ready_.enqueue(k);
  } else {
    results_dropped_.fetch_add(1, std::memory_order_relaxed);
  }
  if (record_ && !record_failed_.load())
    to_record_.enqueue(index);
  else
    free_.enqueue(index);
}

void Engine::tap_raw(const Slot& s) {
  int k;
  if (!tap_free_.try_dequeue(k)) {
    raw_tap_dropped_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  auto& dst = tap_[static_cast<std::size_t>(k)];
  std::memcpy(dst.data(), s.raw.data(), dst.size() * sizeof(float));  // same size: no allocation
  tap_ready_.enqueue(k);  // capacity = tap pool size: never allocates
}

void Engine::worker_loop() {
  name_this_thread("mt-dsp");
  bool self_stop_requested = false;
  while (true) {
    int j;
    while (recorded_.try_dequeue(j)) free_.enqueue(j);
    int i;
    const bool got = filled_.wait_dequeue_timed(i, kWorkerWait);
    if (got) process_slot(i);
    if (!got && stopping_.load() && filled_.size_approx() == 0) break;
    // A device that ended is drained first; a recording that failed stops the
    // engine at once (there is nothing to keep the frames for).
    if (!self_stop_requested &&
        (((device_ended_.load() || limit_reached_.load()) && filled_.size_approx() == 0) ||
         record_failed_.load())) {
      if (limit_reached_.load() && !device_ended_.load()) set_end_reason("duration reached", true);
      // Stop from a thread of our own: stop() joins the worker and the device.
      self_stop_requested = true;
      std::lock_guard lock(control_);
      if (!stopping_.load())
        watchdog_ = std::thread([this] {
          const bool failed = device_failed_.load() || record_failed_.load();
          finish(failed ? EngineState::kFailed : EngineState::kStopped, end_reason());
        });
    }
  }
  // Frames dropped after the last one that arrived: process them too, so the
  // count and the recording end where the device stopped.
  const std::int64_t trailing = next_sequence_.load() - expected_sequence_;
  for (std::int64_t k = 0; k < trailing; ++k) {
    pipeline_->process_frame(nan_frame_.data(), scratch_);
    frames_processed_.fetch_add(1, std::memory_order_relaxed);
    if (precise_) push_precise(-1);
  }
  expected_sequence_ += std::max<std::int64_t>(trailing, 0);
  // The last frames held for the precise estimator: past the end there is
  // nothing to smooth with, so its taps renormalize over what there is.
  while (precise_ && held_count_ > 0) push_precise(-1);
  trailing_gap_ = std::max<std::int64_t>(trailing, 0);
  worker_done_ = true;
}

void Engine::write_gap(int frames, SampleIndex first_end) {
  const int L = rig_.matched_filter_length;
  for (auto& p : gap_result_.pairs) {
    p.valid = false;
    p.reason = InvalidReason::kNonFinite;
    p.distance_m = p.distance_uncalibrated_m = std::nan("");
  }
  std::vector<double> none(static_cast<std::size_t>(rig_.pair_count()), std::nan(""));
  for (int g = 0; g < frames; ++g) {
    gap_result_.end = first_end + static_cast<SampleIndex>(g) * frame_size_;
    gap_result_.time_s = window_time_s(gap_result_.end, L, rig_.sample_rate_hz);
    gap_result_.window_full = gap_result_.end >= L;
    record_->write(nan_frame_.data(), frame_size_, channels_, gap_result_, none);
  }
}

// ---- writer ----------------------------------------------------------------

void Engine::writer_loop() {
  name_this_thread("mt-writer");
  std::pair<double, std::string> event;
  auto fail = [&](const std::string& why) {
    if (!record_failed_.exchange(true)) set_end_reason(why, true);
  };
  while (true) {
    int i;
    const bool got = to_record_.wait_dequeue_timed(i, kWriterWait);
    if (got) {
      Slot& s = slots_[static_cast<std::size_t>(i)];
      if (record_ && !record_failed_.load()) {
        try {
          write_gap(s.gap_before,
                    s.result.end - static_cast<SampleIndex>(s.gap_before) * frame_size_);
          record_->write(s.raw.data(), frame_size_, channels_, s.result, s.reference_m);
          frames_recorded_.fetch_add(1, std::memory_order_relaxed);
        } catch (const std::exception& e) {
          fail(std::string("recording failed: ") + e.what());
        }
      }
      recorded_.enqueue(i);
    }
    if (record_ && !record_failed_.load()) {
      try {
        {
          std::lock_guard lock(events_mutex_);
          while (events_.try_dequeue(event)) record_->add_event(event.first, event.second);
        }
        std::string why;
        if (!record_->poll(why)) fail(why);
      } catch (const std::exception& e) {
        fail(std::string("recording failed: ") + e.what());
      }
    }
    if (!got && stopping_.load() && worker_done_.load() && to_record_.size_approx() == 0) break;
  }
  if (record_ && !record_failed_.load() && trailing_gap_.load() > 0) {
    try {
      write_gap(static_cast<int>(trailing_gap_.load()),
                (expected_sequence_ - trailing_gap_.load() + 1) * frame_size_);
    } catch (const std::exception& e) {
      set_end_reason(std::string("recording failed: ") + e.what(), true);
    }
  }
  if (record_) {
    try {
      // The device has stopped (finish() stops it before stopping_ is set).
      record_->device_health(device_->health(), overruns_.load());
      record_->close(end_reason());
    } catch (const std::exception&) {
      // close() leaves a valid file or reports nothing more to do; the reason
      // was already recorded.
    }
  }
}

// ---- consumers -------------------------------------------------------------

int Engine::poll_results(
    const std::function<void(const FrameResult&, const std::vector<double>&)>& f) {
  int n = 0, k;
  while (published_ready_.try_dequeue(k)) {
    f(published_[static_cast<std::size_t>(k)], published_reference_[static_cast<std::size_t>(k)]);
    published_free_.enqueue(k);
    ++n;
  }
  return n;
}

int Engine::poll_raw(const std::function<void(const float*, int, int)>& f) {
  int n = 0, k;
  while (tap_ready_.try_dequeue(k)) {
    f(tap_[static_cast<std::size_t>(k)].data(), frame_size_, channels_);
    tap_free_.enqueue(k);
    ++n;
  }
  return n;
}

double Engine::add_event(const std::string& label) {
  // The time of the call, not of the writer's next turn (up to 50 ms later).
  const double t = newest_time_s_.load();
  std::lock_guard lock(events_mutex_);
  events_.enqueue({t, label});
  return t;
}

EngineStats Engine::stats() const {
  EngineStats s;
  s.frames_in = frames_in_.load();
  s.frames_processed = frames_processed_.load();
  s.overruns = overruns_.load();
  s.results_dropped = results_dropped_.load();
  s.frames_recorded = frames_recorded_.load();
  s.raw_tap_dropped = raw_tap_dropped_.load();
  s.pool_in_use = static_cast<int>(slots_.size()) - static_cast<int>(free_.size_approx());
  s.last_latency_us = last_latency_us_.load();
  return s;
}

EngineStatus Engine::status() const {
  std::lock_guard lock(control_);
  return status_;
}

std::vector<double> Engine::latency_history_us() const {
  std::lock_guard lock(latency_mutex_);
  const std::size_t n = std::min(latency_next_, kLatencyHistory);
  return {latency_ring_.begin(), latency_ring_.begin() + static_cast<std::ptrdiff_t>(n)};
}

}  // namespace metrack::io
