// The real-time engine on the simulated device (issue 5): every frame, one
// path, faults, finalization (as LabRecorder's recording_finalization tests).
#include "io/engine/engine.h"

#include <dirent.h>
#include <chrono>
#include <cmath>
#include <mutex>
#include <thread>

#include <gtest/gtest.h>

#include "io/device/sim_device.h"
#include "tests/support/sim_fixture.h"

namespace metrack::io {
namespace {

using namespace std::chrono_literals;

// Captures what the writer thread would write; can be told to fail or stall.
class FakeRecord : public RecordTarget {
 public:
  void write(const float* raw, int frames, int channels, const FrameResult& r,
             const std::vector<double>& reference_m) override {
    if (stall) std::this_thread::sleep_for(*stall);
    std::lock_guard lock(mutex);
    raw_frames += frames;
    (void)raw;
    (void)channels;
    if (r.window_full) {
      ends.push_back(r.end);
      distances.push_back(r.pairs[2].valid ? r.pairs[2].distance_m : std::nan(""));
      reference.push_back(reference_m[2]);
      errors_m.push_back(0.0);
      int valid = 0;
      for (std::size_t p = 0; p < r.pairs.size(); ++p)
        if (r.pairs[p].valid && std::isfinite(reference_m[p])) {
          errors_m.back() += std::abs(r.pairs[p].distance_m - reference_m[p]);
          ++valid;
        }
      errors_m.back() = valid > 0 ? errors_m.back() / valid : std::nan("");
    }
  }
  void add_event(double t, const std::string& label) override {
    std::lock_guard lock(mutex);
    events.emplace_back(t, label);
  }
  bool poll(std::string& why) override {
    ++polls;
    if (fail_after_frames && raw_frames >= *fail_after_frames) {
      why = "disk full: 10 MB left";
      return false;
    }
    return true;
  }
  void close(const std::string& reason) override {
    std::lock_guard lock(mutex);
    ++closes;
    end_reason = reason;
  }
  std::mutex mutex;
  std::int64_t raw_frames = 0;
  std::vector<SampleIndex> ends;
  std::vector<double> distances, reference;
  std::vector<double> errors_m;  // per frame: mean |distance - truth| over the valid pairs
  std::vector<std::pair<double, std::string>> events;
  std::optional<std::int64_t> fail_after_frames;
  std::optional<std::chrono::milliseconds> stall;
  int polls = 0, closes = 0;
  std::string end_reason;
};

SimDeviceOptions sim_options(bool real_time, std::optional<double> duration) {
  SimDeviceOptions o;
  o.simulation = test::sim_config(sim::Scenario::kGait, "default", 7);
  o.real_time = real_time;
  o.duration_s = duration;
  return o;
}

int thread_count() {
  int n = 0;
  if (DIR* d = opendir("/proc/self/task")) {
    while (dirent* e = readdir(d)) n += e->d_name[0] != '.';
    closedir(d);
  }
  return n;
}

TEST(Engine, AsFastAsPossibleKeepsEveryFrameAndMatchesTheOfflinePipeline) {
  SimDevice device(sim_options(false, 20.0));
  Engine engine(device.rig());
  FakeRecord record;
  engine.start(device, &record);
  ASSERT_TRUE(engine.wait_stopped(60s));
  const EngineStats s = engine.stats();
  EXPECT_EQ(s.frames_in, 20 * 48000 / 512);
  EXPECT_EQ(s.frames_processed, s.frames_in);
  EXPECT_EQ(s.overruns, 0);
  EXPECT_EQ(engine.status().state, EngineState::kStopped);
  EXPECT_EQ(record.closes, 1);
  EXPECT_EQ(record.end_reason, "end of input");
  EXPECT_EQ(record.raw_frames, s.frames_in * 512);

  // One path: the same samples through FramePipeline directly give the same
  // distances, bit for bit.
  sim::Simulator simulator(sim_options(false, 20.0).simulation);
  PipelineOptions po;
  po.input_channel_count = simulator.channel_count();
  FramePipeline pipeline(simulator.rig(), po);
  std::vector<double> offline;
  test::run_sim(simulator, pipeline, static_cast<int>(s.frames_in), [&](const FrameResult& r) {
    if (r.window_full) offline.push_back(r.pairs[2].valid ? r.pairs[2].distance_m : std::nan(""));
  });
  ASSERT_EQ(offline.size(), record.distances.size());
  for (std::size_t i = 0; i < offline.size(); ++i) {
    if (std::isnan(offline[i]))
      EXPECT_TRUE(std::isnan(record.distances[i]));
    else
      ASSERT_EQ(offline[i], record.distances[i]) << i;
  }
  // The simulated device gives the truth as reference.
  EXPECT_TRUE(std::isfinite(record.reference.back()));
  EXPECT_NEAR(record.reference.back(), record.distances.back(), 0.05);
}

double mean_finite(const std::vector<double>& v) {
  double sum = 0.0;
  int n = 0;
  for (const double x : v)
    if (std::isfinite(x)) {
      sum += x;
      ++n;
    }
  return n > 0 ? sum / n : std::nan("");
}

// The causal precise estimator (issue 13) in the engine: each result is held
// until its smoothing is complete, then goes on in order. Against the same
// samples through FramePipeline and estimator::LivePrecise directly (tested
// against the offline smoothing in live_precise_test): the same distances,
// bit for bit, every frame, the last ones included. On ideal hardware the
// slope fit removes the leakage, so the error to the truth drops.
TEST(Engine, PreciseGivesEveryFrameInOrderAsThePipelineAndLiveSmoothingDo) {
  SimDeviceOptions o = sim_options(false, 10.0);
  o.simulation = test::sim_config(sim::Scenario::kGait, "none", 7);
  FakeRecord paper_record, precise_record;
  for (const bool precise : {false, true}) {
    SimDevice device(o);
    EngineOptions eo;
    eo.precise = precise;
    Engine engine(device.rig(), eo);
    FakeRecord& record = precise ? precise_record : paper_record;
    engine.start(device, &record);
    ASSERT_TRUE(engine.wait_stopped(60s));
    const EngineStats s = engine.stats();
    EXPECT_EQ(s.frames_in, 10 * 48000 / 512);
    EXPECT_EQ(record.raw_frames, s.frames_in * 512);
    EXPECT_EQ(record.closes, 1);
  }
  ASSERT_EQ(precise_record.ends.size(), paper_record.ends.size());
  EXPECT_EQ(precise_record.ends, paper_record.ends);

  sim::Simulator simulator(o.simulation);
  PipelineOptions po = test::options_for(simulator);
  po.amplitude_slopes = true;
  FramePipeline pipeline(simulator.rig(), po);
  estimator::LivePrecise live(simulator.rig().pair_count(),
                              estimator::live_smoothing(48000.0 / 512.0));
  std::vector<FrameResult> held;  // frames by index, kept whole for the test
  std::vector<double> want;
  const auto take_centre = [&] {
    const std::int64_t c = live.centre();
    if (c < 0) return;
    FrameResult& r = held[static_cast<std::size_t>(c)];
    live.apply(pipeline, r);
    if (r.window_full) want.push_back(r.pairs[2].valid ? r.pairs[2].distance_m : std::nan(""));
  };
  test::run_sim(simulator, pipeline, 10 * 48000 / 512, [&](const FrameResult& r) {
    held.push_back(r);
    live.push(r);
    take_centre();
  });
  for (int k = 0; k < live.delay_frames(); ++k) {
    live.push_gap();
    take_centre();
  }
  ASSERT_EQ(want.size(), precise_record.distances.size());
  for (std::size_t i = 0; i < want.size(); ++i) {
    if (std::isnan(want[i]))
      EXPECT_TRUE(std::isnan(precise_record.distances[i])) << i;
    else
      ASSERT_EQ(want[i], precise_record.distances[i]) << i;
  }
  const double paper_mae = mean_finite(paper_record.errors_m);
  const double precise_mae = mean_finite(precise_record.errors_m);
  EXPECT_LT(precise_mae, 0.5 * paper_mae) << "paper " << paper_mae << " m, precise " << precise_mae;
}

TEST(Engine, StartAndStopManyTimesWithoutLeakingThreads) {
  SimDevice device(sim_options(true, std::nullopt));
  Engine engine(device.rig());
  const int baseline = thread_count();
  for (int i = 0; i < 15; ++i) {
    engine.start(device);
    std::this_thread::sleep_for(30ms);
    EXPECT_TRUE(engine.running());
    const auto t0 = std::chrono::steady_clock::now();
    engine.stop();
    EXPECT_LT(std::chrono::steady_clock::now() - t0, 500ms);  // stop does not hang
    EXPECT_FALSE(engine.running());
    engine.stop();  // a second stop is harmless
    EXPECT_GT(engine.stats().frames_in, 0);
  }
  EXPECT_EQ(thread_count(), baseline);
}

TEST(Engine, ResultsReachAConsumerThatPolls) {
  SimDevice device(sim_options(true, std::nullopt));
  Engine engine(device.rig());
  engine.start(device);
  int got = 0;
  double last_time = -1, last_distance = 0;
  for (int k = 0; k < 30; ++k) {  // ~1 s at 30 Hz
    std::this_thread::sleep_for(33ms);
    got += engine.poll_results([&](const FrameResult& r, const std::vector<double>& ref) {
      EXPECT_GT(r.time_s, last_time);  // in order
      last_time = r.time_s;
      if (r.window_full && r.pairs[0].valid) last_distance = r.pairs[0].distance_m;
      EXPECT_EQ(ref.size(), 8u);
    });
  }
  engine.stop();
  EXPECT_GT(got, 60);  // ~93 frames/s
  EXPECT_EQ(engine.stats().results_dropped, 0);
  EXPECT_GT(last_distance, 0.05);
}

TEST(Engine, DeviceFailureEndsTheRecordingCleanlyWithTheReason) {
  SimDeviceOptions o = sim_options(false, std::nullopt);
  o.fail_after = 48000;
  SimDevice device(o);
  Engine engine(device.rig());
  FakeRecord record;
  engine.start(device, &record);
  ASSERT_TRUE(engine.wait_stopped(30s));
  EXPECT_EQ(engine.status().state, EngineState::kFailed);
  EXPECT_NE(engine.status().message.find("device failed"), std::string::npos);
  EXPECT_EQ(record.closes, 1);
  EXPECT_NE(record.end_reason.find("device failed"), std::string::npos) << record.end_reason;
  // Everything delivered up to the failure was recorded.
  EXPECT_GE(record.raw_frames, 48000);
  EXPECT_EQ(record.raw_frames, engine.stats().frames_in * 512);
  engine.stop();
  EXPECT_EQ(record.closes, 1);
}

TEST(Engine, ARecordingThatCannotGoOnStopsTheEngine) {
  SimDevice device(sim_options(false, std::nullopt));
  Engine engine(device.rig());
  FakeRecord record;
  record.fail_after_frames = 96000;
  engine.start(device, &record);
  ASSERT_TRUE(engine.wait_stopped(30s));
  EXPECT_EQ(engine.status().state, EngineState::kFailed);
  EXPECT_NE(engine.status().message.find("disk full"), std::string::npos)
      << engine.status().message;
  EXPECT_EQ(record.end_reason, "disk full: 10 MB left");
  EXPECT_EQ(record.closes, 1);
}

// A writer far slower than real time with a small pool: the device thread
// must drop frames. The worker fills the gaps with NaN frames, so frames
// processed equals frames delivered and the time stamps stay on the grid.
// With the precise estimator its held frames and the NaN stand-ins of
// dropped ones must interleave in order too.
void expect_overruns_keep_every_frame_in_order(bool precise) {
  SimDevice device(sim_options(true, 1.0));
  EngineOptions eo;
  eo.pool_frames = 8;
  eo.precise = precise;
  Engine engine(device.rig(), eo);
  FakeRecord record;
  record.stall = 20ms;
  engine.start(device, &record);
  ASSERT_TRUE(engine.wait_stopped(30s));
  const EngineStats s = engine.stats();
  EXPECT_GT(s.overruns, 0);
  EXPECT_EQ(s.frames_processed, s.frames_in);
  EXPECT_EQ(record.raw_frames, s.frames_in * 512);  // gaps recorded as NaN frames
  ASSERT_FALSE(record.ends.empty());
  EXPECT_EQ(record.ends.back(), s.frames_in * 512);
  for (std::size_t i = 1; i < record.ends.size(); ++i)
    ASSERT_EQ(record.ends[i], record.ends[i - 1] + 512) << i;
}

TEST(Engine, OverrunsAreCountedAndTheSampleIndexStaysExact) {
  expect_overruns_keep_every_frame_in_order(false);
}

TEST(Engine, OverrunsWithThePreciseEstimatorKeepEveryFrameInOrder) {
  expect_overruns_keep_every_frame_in_order(true);
}

TEST(Engine, EventsReachTheRecording) {
  SimDevice device(sim_options(true, std::nullopt));
  Engine engine(device.rig());
  FakeRecord record;
  engine.start(device, &record);
  std::this_thread::sleep_for(200ms);
  engine.add_event("speed change");
  std::this_thread::sleep_for(200ms);
  engine.stop();
  ASSERT_EQ(record.events.size(), 1u);
  EXPECT_EQ(record.events[0].second, "speed change");
  EXPECT_GT(record.events[0].first, 0.1);
}

TEST(Engine, ChannelMismatchIsAClearError) {
  SimDevice device(sim_options(true, std::nullopt));
  Rig rig = device.rig();
  rig.sensors[3].elements[2].input_channel = 30;
  Engine engine(rig);
  try {
    engine.start(device);
    FAIL();
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("input channels"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(engine.running());
}

TEST(Engine, RawTapHandsOutTheDeviceFramesAndDropsOnlyForItselfWhenFull) {
  constexpr int kTapFrames = 16;
  SimDevice device(sim_options(true, 1.2));
  EngineOptions eo;
  eo.raw_tap_frames = kTapFrames;
  Engine engine(device.rig(), eo);
  EXPECT_EQ(engine.poll_raw([](const float*, int, int) { FAIL(); }), 0);  // nothing before start
  engine.start(device);
  std::vector<std::vector<float>> tapped;
  int tap_channels = 0;
  auto take = [&](const float* raw, int frames, int channels) {
    tap_channels = channels;
    tapped.emplace_back(raw, raw + static_cast<std::size_t>(frames) * channels);
    EXPECT_EQ(frames, 512);
  };
  // A consumer that keeps up gets every frame.
  const auto t0 = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() - t0 < 300ms) {
    engine.poll_raw(take);
    std::this_thread::sleep_for(5ms);
  }
  EXPECT_EQ(engine.stats().raw_tap_dropped, 0);
  const std::size_t kept = tapped.size();
  EXPECT_GT(kept, 15u);
  // A consumer that stalls (0.4 s, ~37 frames) gets at most the tap's pool,
  // and the engine itself loses nothing.
  std::this_thread::sleep_for(400ms);
  const int burst = engine.poll_raw([](const float*, int, int) {});
  EXPECT_LE(burst, kTapFrames);
  EXPECT_GT(engine.stats().raw_tap_dropped, 0);
  ASSERT_TRUE(engine.wait_stopped(10s));
  const EngineStats s = engine.stats();
  EXPECT_EQ(s.overruns, 0);
  EXPECT_EQ(s.frames_processed, s.frames_in);

  // The frames of the first phase are the device's first frames, bit for bit.
  sim::Simulator simulator(sim_options(true, 1.2).simulation);
  ASSERT_EQ(tap_channels, simulator.channel_count());
  std::vector<float> expected(static_cast<std::size_t>(512) * simulator.channel_count());
  for (std::size_t k = 0; k < kept; ++k) {
    simulator.render(expected.data(), 512);
    ASSERT_EQ(tapped[k], expected) << "frame " << k;
  }
}

}  // namespace
}  // namespace metrack::io
