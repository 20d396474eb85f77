// `record`'s coil alarms: a recording whose shunt input is unconnected (the
// interface reads digital zero there) tells the alarm as it starts, naming
// the coil, its output and its shunt input, marks it in the session, and
// sums it up per coil; a healthy recording has none.
#include "io/jobs/record.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "io/audio_file.h"
#include "io/jobs/simulate.h"
#include "io/session_h5/session_reader.h"
#include "tests/support/temp_dir.h"

namespace metrack::io {
namespace {

// A replay of `audio` with `rig` into `out`: at 1x (as a live recording
// runs: the job sees every frame while the session records), or as fast as
// the engine takes it.
RecordReport replay(const std::string& rig, const std::string& audio, const std::string& out,
                    std::vector<std::string>* told, bool real_time) {
  RecordOptions o;
  o.source.kind = SourceKind::kReplay;
  o.source.real_time = real_time;
  o.source.replay_path = audio;
  o.source.rig_path = rig;
  o.raw = false;
  o.out_path = out;
  o.on_alarm = [told](const std::string& line) { told->push_back(line); };
  return run_record(o);
}

TEST(RecordJob, AnUnconnectedShuntIsToldNamedMarkedAndSummedUp) {
  test::TempDir dir;
  SimulateOptions s;
  s.duration_s = 3.0;
  s.out_dir = dir.file("rec");
  const SimulateResult sim = run_simulate(s);

  // Input 12 carries coil A0.x's shunt (the simulated rig's wiring): zero it.
  constexpr int kShunt = 12;
  AudioReader in(sim.audio_path);
  const int channels = in.info().channels;
  std::vector<float> samples(static_cast<std::size_t>(in.info().frames) * channels);
  ASSERT_EQ(in.read(samples.data(), in.info().frames), in.info().frames);
  for (std::size_t i = kShunt; i < samples.size(); i += static_cast<std::size_t>(channels))
    samples[i] = 0.0f;
  {
    AudioWriter out(dir.file("open-shunt.wav"), channels, in.info().sample_rate_hz);
    out.write(samples.data(), in.info().frames);
    out.close();
  }

  std::vector<std::string> told;
  const RecordReport r =
      replay(sim.rig_path, dir.file("open-shunt.wav"), dir.file("open-shunt.h5"), &told, true);
  ASSERT_TRUE(r.closed_cleanly) << r.end_reason;
  ASSERT_FALSE(told.empty());
  EXPECT_NE(told.front().find("coil alarm: A0.x (output 0, shunt input 12)"), std::string::npos)
      << told.front();
  EXPECT_NE(told.front().find("open or silent"), std::string::npos) << told.front();
  ASSERT_EQ(r.coil_alarms.size(), 1u);  // the other five coils are fine
  EXPECT_NE(r.coil_alarms[0].find("coil A0.x (output 0, shunt input 12): in alarm in"),
            std::string::npos)
      << r.coil_alarms[0];
  const auto events = SessionReader(dir.file("open-shunt.h5")).read_events();
  bool marked = false;
  for (const auto& e : events) marked |= e.label.find("coil alarm: A0.x") != std::string::npos;
  EXPECT_TRUE(marked) << events.size() << " events";

  // The same recording as simulated: no alarm at all.
  told.clear();
  const RecordReport healthy =
      replay(sim.rig_path, sim.audio_path, dir.file("healthy.h5"), &told, false);
  EXPECT_TRUE(told.empty()) << told.front();
  EXPECT_TRUE(healthy.coil_alarms.empty()) << healthy.coil_alarms.front();
}

// The simulated rig has no audio host: the session and the report say so
// (no latency, NaN in /device) and count nothing lost; a file written before
// /device existed is still read (device_stats() absent: checked in
// tests/io/session_h5/session_roundtrip_test.cpp by the older layout).
TEST(RecordJob, TheSimulatedRigRecordsNoLatencyAndNoLostBlocks) {
  test::TempDir dir;
  RecordOptions o;
  o.source.kind = SourceKind::kSimulated;
  o.source.fast = true;
  o.duration_s = 1.0;
  o.raw = false;
  o.out_path = dir.file("sim.h5");
  const RecordReport r = run_record(o);
  ASSERT_TRUE(r.closed_cleanly) << r.end_reason;
  EXPECT_FALSE(r.device.input_latency_s.has_value());
  EXPECT_FALSE(r.device.output_latency_s.has_value());
  EXPECT_FALSE(r.device.loopback_offset_samples.has_value());
  EXPECT_EQ(r.device.input_overflows, 0u);
  EXPECT_EQ(r.device.output_underflows, 0u);
  EXPECT_NE(r.device.to_string().find("no latency (no audio host)"), std::string::npos)
      << r.device.to_string();
  EXPECT_NE(r.device.to_string().find("0 input overflows, 0 output underflows"), std::string::npos)
      << r.device.to_string();

  const SessionReader back(o.out_path);
  ASSERT_TRUE(back.device_stats().has_value());
  const SessionDeviceStats& d = *back.device_stats();
  EXPECT_TRUE(std::isnan(d.input_latency_s));
  EXPECT_TRUE(std::isnan(d.output_latency_s));
  EXPECT_TRUE(std::isnan(d.loopback_offset_samples));
  EXPECT_EQ(d.input_overflows, 0);
  EXPECT_EQ(d.output_underflows, 0);
  EXPECT_EQ(d.dropped_frames, r.stats.overruns);
}

}  // namespace
}  // namespace metrack::io
