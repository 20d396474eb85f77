// `record --lsl` (io/jobs/lsl_live.h) read by the real liblsl, in a private network
// namespace: a real-time replay of a simulated recording with characterized elements
// (absolute phases: a pose per pair) whose coil A0.x loses its shunt signal part-way
// (a coil alarm). Consumers connect before the recording starts (wait_for_consumer_s)
// and then stall for longer than 5 s: the session loses nothing, and afterwards every
// frame's distances and poses arrive with the session's values and stamps t0 + time_s,
// and the events stream carries the session's start, its coil alarm and its stop on
// the same clock.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <future>
#include <string>
#include <thread>
#include <vector>

#include <Eigen/Geometry>
#include <pugixml.hpp>

#include "io/audio_file.h"
#include "io/jobs/lsl_stream.h"
#include "io/jobs/record.h"
#include "io/jobs/simulate.h"
#include "io/session_h5/session_reader.h"
#include "tests/io/lsl/liblsl_api.h"
#include "tests/support/temp_dir.h"

namespace metrack::io {
namespace {

using lsl::test::LibLsl;
constexpr double kSeconds = 6.0;
constexpr double kShuntLostAtS = 3.0;  // input 12 (coil A0.x's shunt) reads zero from here

lsl::test::lsl_inlet open_inlet(const LibLsl& lsl, const std::string& name, lsl::test::lsl_streaminfo* keep) {
  lsl::test::lsl_streaminfo found[2] = {};
  if (lsl.resolve_byprop(found, 2, "name", name.c_str(), 1, 5.0) != 1) return nullptr;
  *keep = found[0];
  lsl::test::lsl_inlet in = lsl.create_inlet(found[0], 360, 0, 1);
  int32_t ec = 0;
  lsl.open_stream(in, 5.0, &ec);
  return ec == 0 ? in : nullptr;
}

TEST(LslLiveRecord, AStalledConsumerCostsTheSessionNothingAndThenGetsEveryFrameEventAndPose) {
  const LibLsl& lsl = LibLsl::get();
  const test::TempDir dir;
  SimulateOptions s;
  s.duration_s = kSeconds;
  s.rig_phases = true;
  s.out_dir = dir.file("sim");
  const SimulateResult sim = run_simulate(s);
  {
    AudioReader in(sim.audio_path);
    const int channels = in.info().channels;
    std::vector<float> samples(static_cast<std::size_t>(in.info().frames) * channels);
    ASSERT_EQ(in.read(samples.data(), in.info().frames), in.info().frames);
    const auto from = static_cast<std::size_t>(kShuntLostAtS * in.info().sample_rate_hz);
    for (std::size_t f = from; f < static_cast<std::size_t>(in.info().frames); ++f)
      samples[f * channels + 12] = 0.0f;
    AudioWriter out(dir.file("shunt-lost.wav"), channels, in.info().sample_rate_hz);
    out.write(samples.data(), in.info().frames);
    out.close();
  }
  RecordOptions o;
  o.source.kind = SourceKind::kReplay;
  o.source.real_time = true;
  o.source.replay_path = dir.file("shunt-lost.wav");
  o.source.rig_path = sim.rig_path;
  o.raw = false;
  o.out_path = dir.file("live.h5");
  LslLiveOptions live;
  live.names.prefix = "livetest";
  live.wait_for_consumer_s = 20.0;
  o.lsl = live;
  auto job = std::async(std::launch::async, [&] { return run_record(o); });

  lsl::test::lsl_streaminfo infos[3] = {};
  lsl::test::lsl_inlet events = open_inlet(lsl, "livetest-events", &infos[0]);
  lsl::test::lsl_inlet poses = open_inlet(lsl, "livetest-poses", &infos[1]);
  ASSERT_NE(events, nullptr);
  ASSERT_NE(poses, nullptr);
  lsl::test::lsl_inlet distances = open_inlet(lsl, "livetest-distances", &infos[2]);  // the recording starts
  ASSERT_NE(distances, nullptr);
  int32_t ec = 0;
  // The pose stream's info: 7 channels per pair, labelled and with units.
  lsl::test::lsl_streaminfo full = lsl.get_fullinfo(poses, 5.0, &ec);
  ASSERT_EQ(ec, 0);
  char* xml = lsl.get_xml(full);
  pugi::xml_document doc;
  ASSERT_TRUE(doc.load_string(xml));
  lsl.destroy_string(xml);
  lsl.destroy_streaminfo(full);

  // The consumers read nothing while the whole recording runs (over 5 s).
  const auto stalled_since = std::chrono::steady_clock::now();
  const RecordReport r = job.get();
  EXPECT_GE(std::chrono::steady_clock::now() - stalled_since, std::chrono::seconds(5));
  ASSERT_TRUE(r.closed_cleanly) << r.end_reason;
  EXPECT_EQ(r.stats.overruns, 0);
  EXPECT_EQ(r.lsl_dropped, 0u);
  const SessionReader reader(o.out_path);
  const SessionData want = reader.read_all();
  const int P = want.layout.pairs();
  // Every frame of the audio is in the session.
  EXPECT_EQ(want.frame_count(), static_cast<std::int64_t>(kSeconds * want.layout.sample_rate_hz) / want.layout.frame_size);
  ASSERT_TRUE(reader.has_pose());

  const pugi::xml_node info = doc.child("info");
  EXPECT_STREQ(info.child_value("type"), "MoCap");
  EXPECT_EQ(info.child("channel_count").text().as_int(), 7 * P);
  const char* axes[7] = {"x", "y", "z", "qw", "qx", "qy", "qz"};
  int c = 0;
  for (pugi::xml_node ch : info.child("desc").child("channels").children("channel")) {
    ASSERT_LT(c, 7 * P);
    EXPECT_EQ(std::string(ch.child_value("label")), want.layout.pair_names[c / 7] + "." + axes[c % 7]);
    EXPECT_STREQ(ch.child_value("unit"), c % 7 < 3 ? "metres" : "normalized");
    ++c;
  }
  EXPECT_EQ(c, 7 * P);

  std::vector<float> d(P), q(7 * P);
  std::vector<double> stamps;
  int poses_seen = 0;
  for (std::int64_t f = 0; f < want.frame_count(); ++f) {
    const double stamp = lsl.pull_sample_f(distances, d.data(), P, 2.0, &ec);
    ASSERT_NE(stamp, 0.0) << "frame " << f << " did not arrive";
    const double pose_stamp = lsl.pull_sample_f(poses, q.data(), 7 * P, 2.0, &ec);
    ASSERT_EQ(pose_stamp, stamp) << "frame " << f;
    stamps.push_back(stamp);
    for (int p = 0; p < P; ++p) {
      if (want.reason[p][f] == 0)
        EXPECT_EQ(d[p], static_cast<float>(want.distance_m[p][f])) << "frame " << f << " pair " << p;
      else
        EXPECT_TRUE(std::isnan(d[p])) << "frame " << f << " pair " << p;
      const double* x = want.pose_position_m[p].data() + 3 * f;
      const float* g = q.data() + 7 * p;
      if (!std::isfinite(x[0])) {
        for (int k = 0; k < 7; ++k) EXPECT_TRUE(std::isnan(g[k])) << "frame " << f << " pair " << p;
        continue;
      }
      ++poses_seen;
      for (int k = 0; k < 3; ++k) EXPECT_EQ(g[k], static_cast<float>(x[k])) << "frame " << f << " pair " << p;
      // The quaternion turns back into the session's rotation (columns: the sensor's axes).
      const Eigen::Quaterniond quat(g[3], g[4], g[5], g[6]);
      EXPECT_NEAR(quat.norm(), 1.0, 1e-6);
      EXPECT_GE(g[3], 0.0f);
      const Eigen::Matrix3d m = quat.normalized().toRotationMatrix();
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
          EXPECT_NEAR(m(i, j), want.pose_rotation[p][9 * f + 3 * i + j], 1e-6) << "frame " << f << " pair " << p;
    }
  }
  EXPECT_GT(poses_seen, P * want.frame_count() / 3);  // the pairs of A1 keep theirs throughout
  // t0 (stamp - time_s) is the earliest estimate of the first second, then fixed
  // (lsl_live.h): one value from 1 s on, and never below it before.
  const double t0 = stamps.back() - want.time_s.back();
  for (std::int64_t f = 0; f < want.frame_count(); ++f) {
    const double o = stamps[static_cast<std::size_t>(f)] - want.time_s[f];
    if (want.time_s[f] >= 1.0)
      EXPECT_NEAR(o, t0, 1e-6) << "frame " << f;
    else
      EXPECT_TRUE(o >= t0 - 1e-6 && o < t0 + 0.1) << "frame " << f << ": " << o - t0;
  }
  // The stamps are the frames' capture times: t0 lies before the recording's end by
  // about its length (the replay paced the audio in real time).
  EXPECT_NEAR(lsl.local_clock() - t0, kSeconds, 3.0);

  // Events: the session's start at its sample 0, its own events (the coil alarm), its stop.
  std::vector<std::pair<double, std::string>> markers;
  for (;;) {
    char* label = nullptr;
    const double stamp = lsl.pull_sample_str(events, &label, 1, 1.0, &ec);
    if (stamp == 0.0) break;
    markers.emplace_back(stamp, label);
    lsl.destroy_string(label);
  }
  ASSERT_GE(want.events.size(), 1u);
  ASSERT_EQ(markers.size(), want.events.size() + 2);
  EXPECT_EQ(markers.front().second, "session start: live.h5");
  EXPECT_NEAR(markers.front().first, t0, 1e-6);
  for (std::size_t k = 0; k < want.events.size(); ++k) {
    EXPECT_EQ(markers[k + 1].second, want.events[k].label);
    EXPECT_NEAR(markers[k + 1].first, t0 + want.events[k].time_s, 1e-6);
  }
  EXPECT_NE(want.events.front().label.find("coil alarm: A0.x"), std::string::npos) << want.events.front().label;
  EXPECT_GT(want.events.front().time_s, kShuntLostAtS);
  EXPECT_EQ(markers.back().second, "session stop: " + want.end_reason);
  EXPECT_NEAR(markers.back().first,
              t0 + static_cast<double>(want.end_sample.back()) / want.layout.sample_rate_hz, 1e-6);
  for (lsl::test::lsl_inlet in : {events, poses, distances}) lsl.destroy_inlet(in);
  for (lsl::test::lsl_streaminfo i : infos) lsl.destroy_streaminfo(i);
}

}  // namespace
}  // namespace metrack::io
