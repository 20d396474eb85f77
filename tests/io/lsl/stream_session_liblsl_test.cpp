// `metrack stream`'s job (io/jobs/lsl_stream.h) read by the real liblsl: a recorded
// session replayed as PREFIX-distances and PREFIX-events, in a private network namespace.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <future>
#include <thread>

#include <Eigen/Geometry>
#include <pugixml.hpp>

#include "core/rig.h"
#include "io/jobs/lsl_stream.h"
#include "io/jobs/record.h"
#include "io/record/session_replay.h"
#include "io/session_h5/session_reader.h"
#include "io/session_h5/session_writer.h"
#include "tests/io/lsl/liblsl_api.h"
#include "tests/support/sim_session.h"
#include "tests/support/temp_dir.h"

namespace metrack::io {
namespace {

using lsl::test::LibLsl;

// A simulated session's frames with two events added (a recording from the simulator
// has none): copied frame by frame through SessionWriter.
std::string session_with_events(const test::TempDir& dir) {
  test::SimSession sim;
  sim.path = dir.file("sim.h5");
  sim.seconds = 2.0;
  (void)test::record_sim_session(sim);
  const SessionReader in(sim.path);
  const SessionData d = in.read_all();
  SessionLayout layout = d.layout;
  layout.raw = false;
  const std::string path = dir.file("events.h5");
  SessionWriter out(path, layout, d.metadata);
  const int P = layout.pairs(), C = layout.coils;
  std::vector<double> dist(P), matrix(P * 9), residual(P);
  std::vector<std::uint8_t> reason(P);
  std::vector<std::complex<double>> current(C);
  for (std::int64_t f = 0; f < d.frame_count(); ++f) {
    for (int p = 0; p < P; ++p) {
      dist[p] = d.distance_m[p][f];
      reason[p] = d.reason[p][f];
      residual[p] = d.phase_residual_rad[p][f];
      for (int k = 0; k < 9; ++k) matrix[p * 9 + k] = d.field_matrix[p][f * 9 + k];
    }
    for (int c = 0; c < C; ++c) current[c] = d.coil_current_a[c][f];
    FrameRecord r;
    r.end_sample = d.end_sample[f];
    r.time_s = d.time_s[f];
    r.distance_m = dist;
    r.reason = reason;
    r.field_matrix = matrix;
    r.phase_residual_rad = residual;
    r.coil_current_a = current;
    out.append_frame(r);
  }
  out.add_event(0.5, "heel strike");
  out.add_event(1.25, "turn");
  out.close("test");
  return path;
}

TEST(LslStreamSession, LiblslReadsTheDistancesAndEventsOfAReplayedSession) {
  const LibLsl& lsl = LibLsl::get();
  const test::TempDir dir;
  const std::string path = session_with_events(dir);
  const SessionReader reader(path);
  const SessionData want = reader.read_all();
  const Rig rig = session_rig(reader);

  StreamSessionOptions options;
  options.session_path = path;
  options.rate = 2.0;
  options.names.prefix = "lsltest";
  options.wait_for_consumer_s = 10.0;
  std::promise<void> serving;
  auto job = std::async(std::launch::async, [&] {
    return stream_session(options, JobContext{}, [&](const std::vector<lsl::StreamInfo>&) { serving.set_value(); });
  });
  serving.get_future().wait();

  lsl::test::lsl_streaminfo found[2] = {};
  ASSERT_EQ(lsl.resolve_byprop(found, 2, "name", "lsltest-distances", 1, 5.0), 1);
  ASSERT_EQ(lsl.get_channel_count(found[0]), want.layout.pairs());
  EXPECT_EQ(lsl.get_nominal_srate(found[0]), want.layout.sample_rate_hz / want.layout.frame_size);
  const std::string source_id = lsl.get_source_id(found[0]);
  EXPECT_NE(source_id.find(rig_fingerprint(rig)), std::string::npos) << source_id;
  lsl::test::lsl_streaminfo found_events[2] = {};
  ASSERT_EQ(lsl.resolve_byprop(found_events, 2, "type", "Markers", 1, 5.0), 1);
  lsl::test::lsl_inlet events = lsl.create_inlet(found_events[0], 360, 0, 1);
  int32_t ec = 0;
  lsl.open_stream(events, 5.0, &ec);
  lsl::test::lsl_inlet inlet = lsl.create_inlet(found[0], 360, 0, 1);

  lsl::test::lsl_streaminfo full = lsl.get_fullinfo(inlet, 5.0, &ec);
  ASSERT_EQ(ec, 0);
  char* xml = lsl.get_xml(full);
  pugi::xml_document doc;
  ASSERT_TRUE(doc.load_string(xml));
  lsl.destroy_string(xml);
  const pugi::xml_node desc = doc.child("info").child("desc");
  std::size_t k = 0;
  for (pugi::xml_node ch : desc.child("channels").children("channel")) {
    ASSERT_LT(k, want.layout.pair_names.size());
    EXPECT_EQ(std::string(ch.child_value("label")), want.layout.pair_names[k]);
    EXPECT_STREQ(ch.child_value("unit"), "metres");
    EXPECT_EQ(std::string(ch.child_value("actuator")) + "-" + ch.child_value("sensor"), want.layout.pair_names[k]);
    ++k;
  }
  EXPECT_EQ(k, want.layout.pair_names.size());
  EXPECT_EQ(std::string(desc.child_value("rig_fingerprint")), rig_fingerprint(rig));
  EXPECT_EQ(std::string(desc.child_value("estimator")), want.layout.estimator);
  lsl.destroy_streaminfo(full);

  lsl.open_stream(inlet, 5.0, &ec);  // the replay starts with this first consumer
  const int P = want.layout.pairs();
  std::vector<float> got(P);
  double offset = NAN;  // stamp - time_s / rate: the same for every frame
  for (std::int64_t f = 0; f < want.frame_count(); ++f) {
    const double stamp = lsl.pull_sample_f(inlet, got.data(), P, 5.0, &ec);
    ASSERT_NE(stamp, 0.0) << "frame " << f << " did not arrive";
    for (int p = 0; p < P; ++p) {
      const bool valid = want.reason[p][f] == 0;
      if (valid)
        EXPECT_EQ(got[p], static_cast<float>(want.distance_m[p][f])) << "frame " << f << " pair " << p;
      else
        EXPECT_TRUE(std::isnan(got[p])) << "frame " << f << " pair " << p;
    }
    const double o = stamp - want.time_s[f] / options.rate;
    if (f == 0) offset = o;
    EXPECT_NEAR(o, offset, 1e-6) << "frame " << f;
  }
  // The replay runs in real time at 2x: the first frame's stamp lies within a second
  // of liblsl's clock when the replay began.
  EXPECT_LT(std::abs(offset - lsl.local_clock() + (want.time_s.back() - 0.0) / options.rate), 1.0);
  for (const SessionEvent& e : want.events) {
    char* label = nullptr;
    const double stamp = lsl.pull_sample_str(events, &label, 1, 5.0, &ec);
    ASSERT_NE(label, nullptr);
    EXPECT_EQ(std::string(label), e.label);
    EXPECT_NEAR(stamp, offset + e.time_s / options.rate, 1e-6);
    lsl.destroy_string(label);
  }
  const StreamSessionReport report = job.get();
  EXPECT_EQ(report.frames, want.frame_count());
  EXPECT_EQ(report.events, 2);
  EXPECT_EQ(report.dropped, 0u);
  lsl.destroy_inlet(inlet);
  lsl.destroy_inlet(events);
  lsl.destroy_streaminfo(found[0]);
  lsl.destroy_streaminfo(found_events[0]);
}

// A session of characterized elements (absolute phases: a pose per pair) replays its
// pose datasets as PREFIX-poses: positions bit for bit, the quaternion the rotation's.
TEST(LslStreamSession, LiblslReadsThePosesOfAReplayedSession) {
  const LibLsl& lsl = LibLsl::get();
  const test::TempDir dir;
  RecordOptions rec;
  rec.source.kind = SourceKind::kSimulated;
  rec.source.fast = true;
  rec.source.simulation.rig_phases = true;
  rec.source.simulation.duration_s = 60.0;
  rec.duration_s = 2.0;
  rec.raw = false;
  rec.out_path = dir.file("poses.h5");
  ASSERT_TRUE(run_record(rec).closed_cleanly);
  const SessionReader reader(rec.out_path);
  ASSERT_TRUE(reader.has_pose());
  const SessionData want = reader.read_all();

  StreamSessionOptions options;
  options.session_path = rec.out_path;
  options.rate = 4.0;
  options.names.prefix = "posetest";
  options.wait_for_consumer_s = 10.0;
  std::promise<void> serving;
  auto job = std::async(std::launch::async, [&] {
    return stream_session(options, JobContext{}, [&](const std::vector<lsl::StreamInfo>&) { serving.set_value(); });
  });
  serving.get_future().wait();
  lsl::test::lsl_streaminfo found[2] = {}, found_d[2] = {};
  ASSERT_EQ(lsl.resolve_byprop(found, 2, "name", "posetest-poses", 1, 5.0), 1);
  ASSERT_EQ(lsl.resolve_byprop(found_d, 2, "name", "posetest-distances", 1, 5.0), 1);
  const int P = want.layout.pairs();
  ASSERT_EQ(lsl.get_channel_count(found[0]), 7 * P);
  EXPECT_STREQ(lsl.get_type(found[0]), "MoCap");
  int32_t ec = 0;
  lsl::test::lsl_inlet poses = lsl.create_inlet(found[0], 360, 0, 1);
  lsl.open_stream(poses, 5.0, &ec);
  lsl::test::lsl_inlet distances = lsl.create_inlet(found_d[0], 360, 0, 1);
  lsl.open_stream(distances, 5.0, &ec);  // the replay starts
  std::vector<float> got(7 * P);
  int finite = 0;
  for (std::int64_t f = 0; f < want.frame_count(); ++f) {
    ASSERT_NE(lsl.pull_sample_f(poses, got.data(), 7 * P, 5.0, &ec), 0.0) << "frame " << f;
    for (int p = 0; p < P; ++p) {
      const double* x = want.pose_position_m[p].data() + 3 * f;
      const float* g = got.data() + 7 * p;
      if (!std::isfinite(x[0])) {
        for (int k = 0; k < 7; ++k) EXPECT_TRUE(std::isnan(g[k])) << "frame " << f << " pair " << p;
        continue;
      }
      ++finite;
      for (int k = 0; k < 3; ++k) EXPECT_EQ(g[k], static_cast<float>(x[k])) << "frame " << f << " pair " << p;
      EXPECT_GE(g[3], 0.0f);
      const Eigen::Matrix3d m = Eigen::Quaterniond(g[3], g[4], g[5], g[6]).normalized().toRotationMatrix();
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
          EXPECT_NEAR(m(i, j), want.pose_rotation[p][9 * f + 3 * i + j], 1e-6) << "frame " << f << " pair " << p;
    }
  }
  EXPECT_GT(finite, P * want.frame_count() / 2);
  const StreamSessionReport report = job.get();
  EXPECT_EQ(report.poses, want.frame_count());
  lsl.destroy_inlet(poses);
  lsl.destroy_inlet(distances);
  lsl.destroy_streaminfo(found[0]);
  lsl.destroy_streaminfo(found_d[0]);
}

}  // namespace
}  // namespace metrack::io
