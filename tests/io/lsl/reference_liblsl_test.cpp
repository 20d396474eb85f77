// The optical reference live from a motion-capture stream (io/lsl/reference_inlet.h,
// io/jobs/lsl_reference.h) published by the real liblsl (1.12, protocol 110), in a
// private network namespace (tests/support/in_private_netns.sh): the simulator's
// reference as a rigid-body stream gives the calibration the reference file gives; a
// stream that breaks its own info mid-way is dropped with what came before kept;
// record --device sim --lsl-reference stores it in the session with its clock offsets.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <thread>

#include "core/error.h"
#include "io/jobs/calibrate.h"
#include "io/jobs/lsl_reference.h"
#include "io/jobs/record.h"
#include "io/jobs/simulate.h"
#include "io/lsl/reference_inlet.h"
#include "io/reference_tsv.h"
#include "io/session_h5/session_reader.h"
#include "io/session_h5/session_reference.h"
#include "tests/io/lsl/liblsl_api.h"
#include "tests/support/temp_dir.h"

namespace metrack::io {
namespace {

using lsl::test::LibLsl;

std::string body_name(std::size_t node) { return "Body" + std::to_string(node + 1); }

// A liblsl outlet of `track`'s nodes as rigid bodies in Qualisys' layout: per body
// x y z (millimetres) and, where the track has them, qw qx qy qz; <object> names the body.
struct RigidBodyOutlet {
  lsl::test::lsl_streaminfo info = nullptr;
  lsl::test::lsl_outlet outlet = nullptr;
  std::vector<int> width;  // channels per node
  RigidBodyOutlet(const char* name, const ReferenceTrack& track, double rate_hz) {
    const LibLsl& lsl = LibLsl::get();
    int channels = 0;
    for (const auto& q : track.orientations) {
      width.push_back(q.empty() ? 3 : 7);
      channels += width.back();
    }
    info = lsl.create_streaminfo(name, "MoCap", channels, rate_hz, lsl::test::cft_float32, "qtm-test");
    auto* list = lsl.append_child(lsl.get_desc(info), "channels");
    const char* types[] = {"PositionX", "PositionY", "PositionZ", "OrientationA", "OrientationB", "OrientationC", "OrientationD"};
    for (std::size_t n = 0; n < track.nodes.size(); ++n)
      for (int k = 0; k < width[n]; ++k) {
        auto* ch = lsl.append_child(list, "channel");
        lsl.append_child_value(ch, "label", (body_name(n) + "_" + std::to_string(k)).c_str());
        lsl.append_child_value(ch, "object", body_name(n).c_str());
        lsl.append_child_value(ch, "type", types[k]);
        lsl.append_child_value(ch, "unit", k < 3 ? "millimeters" : "");
      }
    outlet = lsl.create_outlet(info, 0, 360);
  }
  ~RigidBodyOutlet() {
    LibLsl::get().destroy_outlet(outlet);
    LibLsl::get().destroy_streaminfo(info);
  }
  void push(const ReferenceTrack& track, std::size_t i, double stamp) const {
    std::vector<float> v;
    for (std::size_t n = 0; n < track.nodes.size(); ++n) {
      const Eigen::Vector3d p = track.positions_m[n][i] * 1000.0;
      v.insert(v.end(), {static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())});
      if (width[n] == 7) {
        const Eigen::Quaterniond& q = track.orientations[n][i];
        v.insert(v.end(), {static_cast<float>(q.w()), static_cast<float>(q.x()), static_cast<float>(q.y()),
                           static_cast<float>(q.z())});
      }
    }
    LibLsl::get().push_sample_ftp(outlet, v.data(), stamp, 1);
  }
};

lsl::RigidBodyMap body_map(const ReferenceTrack& track) {
  lsl::RigidBodyMap m;
  for (std::size_t n = 0; n < track.nodes.size(); ++n) m.emplace_back(body_name(n), track.nodes[n]);
  return m;
}

double rate_of(const ReferenceTrack& t) { return (t.time_s.size() - 1) / (t.time_s.back() - t.time_s.front()); }

bool wait_for(const std::function<bool()>& done, double seconds) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (!done()) {
    if (std::chrono::steady_clock::now() > until) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return true;
}

class LslReferenceWithLiblsl : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new test::TempDir;
    SimulateOptions s;
    s.duration_s = 12.0;
    s.seed = 1;
    s.out_dir = dir_->file("train");
    train_ = new SimulateResult(run_simulate(s));
    s.duration_s = 8.0;
    s.seed = 2;
    s.out_dir = dir_->file("val");
    val_ = new SimulateResult(run_simulate(s));
  }
  static void TearDownTestSuite() {
    delete train_;
    delete val_;
    delete dir_;
  }
  static test::TempDir* dir_;
  static SimulateResult* train_;
  static SimulateResult* val_;
};
test::TempDir* LslReferenceWithLiblsl::dir_ = nullptr;
SimulateResult* LslReferenceWithLiblsl::train_ = nullptr;
SimulateResult* LslReferenceWithLiblsl::val_ = nullptr;

TEST_F(LslReferenceWithLiblsl, CalibrationOnTheStreamedReferenceEqualsTheOneOnTheFile) {
  const LibLsl& lsl = LibLsl::get();
  const ReferenceTrack file = read_reference_tsv(train_->reference_path);
  ASSERT_GT(file.time_s.size(), 100u);
  RigidBodyOutlet out("mocap-train", file, rate_of(file));
  lsl::ReferenceInletOptions o;
  o.stream_name = "mocap-train";
  o.map = body_map(file);
  lsl::ReferenceInlet inlet(o);
  EXPECT_EQ(inlet.info().type, "MoCap");
  ASSERT_EQ(lsl.wait_for_consumers(out.outlet, 5.0), 1);
  // The outlet stamps sample i with base + t_i on its LSL clock; the session's time 0
  // is `base` there. Every sample is pushed at once (a stream replayed from a buffer).
  const double base = lsl.local_clock() + 3.0;
  for (std::size_t i = 0; i < file.time_s.size(); ++i) out.push(file, i, base + file.time_s[i]);
  ASSERT_TRUE(wait_for([&] { return inlet.samples() == file.time_s.size(); }, 30.0)) << inlet.samples();
  lsl::ReferenceCapture c = inlet.finish();
  EXPECT_EQ(c.dropped, "");
  ASSERT_FALSE(c.offsets.offset_s.empty());
  // One machine, one clock: the offset measured is the probes' asymmetry alone (about
  // 12 us seen here, liblsl's own time_correction measures alike).
  const double offset = c.offsets.offset_s[0];
  EXPECT_LT(std::abs(offset), 1e-4);
  RecordProperty("time_correction_us", std::to_string(offset * 1e6));
  const ReferenceTrack streamed = to_session_time(std::move(c.track), base);
  ASSERT_EQ(streamed.time_s.size(), file.time_s.size());
  EXPECT_EQ(streamed.nodes, file.nodes);
  for (std::size_t i = 0; i < file.time_s.size(); i += 97) {
    EXPECT_NEAR(streamed.time_s[i], file.time_s[i], 1e-3);
    for (std::size_t n = 0; n < file.nodes.size(); ++n)
      EXPECT_LT((streamed.positions_m[n][i] - file.positions_m[n][i]).norm(), 1e-6) << file.nodes[n];
  }
  // The same training (the paper's gradient descent, calibrate's default) on each
  // reference, validated on one recording with its file. The file's reference is put on
  // the clock the time correction gave (--align OFFSET): the stream carried it exactly
  // but for float32 rounding (about 3e-8 m), while a shift of 12 us alone moves a pair's
  // validation MAE by up to 1e-5 m.
  ReferenceAlignment on_lsl_clock;
  on_lsl_clock.mode = ReferenceAlignment::Mode::kFixed;
  on_lsl_clock.offset_s = offset;
  const RecordingFields va = load_recording(val_->audio_path + ":" + val_->reference_path, val_->rig_path, {}, {}, false);
  TrainOptions t;
  t.method = "paper-gd";
  double mae[2] = {0, 0};
  std::vector<PairEvaluation> evals[2];
  for (int k = 0; k < 2; ++k) {
    // The streamed track in place of the file's, as the wizard holds one (no file).
    RecordingFields tr = load_recording(train_->audio_path + ":" + train_->reference_path, train_->rig_path,
                                        k == 0 ? on_lsl_clock : ReferenceAlignment{}, {}, false);
    if (k == 1) {
      tr.reference = std::make_shared<const ReferenceTrack>(streamed);
      set_reference_offset(tr, 0.0);
    }
    const CalibrateReport r = calibrate_recordings({&tr}, {&va}, t, "fp");
    evals[k] = r.validation;
    mae[k] = summarize(r.validation, true).mean_m;
  }
  ASSERT_EQ(evals[0].size(), evals[1].size());
  EXPECT_GT(mae[0], 0.0);
  EXPECT_NEAR(mae[1], mae[0], 1e-6);
  for (std::size_t p = 0; p < evals[0].size(); ++p)
    EXPECT_NEAR(evals[1][p].after.mae_m, evals[0][p].after.mae_m, 1e-6) << evals[0][p].pair;
}

TEST_F(LslReferenceWithLiblsl, AStreamThatBreaksItsInfoIsDroppedKeepingWhatCameBefore) {
  const LibLsl& lsl = LibLsl::get();
  ReferenceTrack file = read_reference_tsv(train_->reference_path);
  RigidBodyOutlet out("mocap-bad", file, rate_of(file));
  lsl::ReferenceInletOptions o;
  o.stream_name = "mocap-bad";
  o.map = body_map(file);
  lsl::ReferenceInlet inlet(o);
  ASSERT_EQ(lsl.wait_for_consumers(out.outlet, 5.0), 1);
  const double base = lsl.local_clock();
  // Sample 50 of node 0 has a quaternion of norm 2 (or, without one, a position
  // partly NaN): the stream breaks its own info there.
  if (!file.orientations[0].empty())
    file.orientations[0][50].coeffs() *= 2.0;
  else
    file.positions_m[0][50].y() = std::nan("");
  for (std::size_t i = 0; i < 100; ++i) out.push(file, i, base + file.time_s[i]);
  ASSERT_TRUE(wait_for([&] { return !inlet.snapshot().dropped.empty(); }, 10.0));
  const lsl::ReferenceCapture c = inlet.finish();
  EXPECT_EQ(c.track.time_s.size(), 50u);
  EXPECT_NE(c.dropped.find("mocap-bad"), std::string::npos) << c.dropped;
  EXPECT_NE(c.dropped.find("Body1"), std::string::npos) << c.dropped;
}

TEST_F(LslReferenceWithLiblsl, AStreamFasterThanItsNominalRateIsDropped) {
  const LibLsl& lsl = LibLsl::get();
  const ReferenceTrack file = read_reference_tsv(train_->reference_path);
  RigidBodyOutlet out("mocap-fast", file, 50.0);  // says 50 Hz
  lsl::ReferenceInletOptions o;
  o.stream_name = "mocap-fast";
  o.map = body_map(file);
  lsl::ReferenceInlet inlet(o);
  ASSERT_EQ(lsl.wait_for_consumers(out.outlet, 5.0), 1);
  const double base = lsl.local_clock();
  for (std::size_t i = 0; i < 200; ++i) out.push(file, i, base + i / 400.0);  // stamps 400 per second
  ASSERT_TRUE(wait_for([&] { return !inlet.snapshot().dropped.empty(); }, 10.0));
  const lsl::ReferenceCapture c = inlet.finish();
  EXPECT_NE(c.dropped.find("nominal rate of 50"), std::string::npos) << c.dropped;
  EXPECT_EQ(c.track.time_s.size(), 85u);  // 1.5 x 50 + 10 samples in its first second
}

TEST_F(LslReferenceWithLiblsl, AStreamThatIsNoRigidBodiesOrLacksAMappedBodyIsRefused) {
  const ReferenceTrack file = read_reference_tsv(train_->reference_path);
  RigidBodyOutlet out("mocap-map", file, 100.0);
  lsl::ReferenceInletOptions o;
  o.stream_name = "mocap-map";
  o.map = {{"Nobody", "A0"}};
  const std::string e = test::error_message([&] { lsl::ReferenceInlet in(o); });
  EXPECT_NE(e.find("has no rigid body 'Nobody' (mapped to A0)"), std::string::npos) << e;
  o.stream_name = "not-there";
  o.resolve_timeout_s = 0.5;
  const std::string e2 = test::error_message([&] { lsl::ReferenceInlet in(o); });
  EXPECT_NE(e2.find("'not-there': not found"), std::string::npos) << e2;
}

// record --device sim --lsl-reference: the stream's reference, put on the session's
// clock with the offsets the session stores, is the session's reference.
TEST_F(LslReferenceWithLiblsl, RecordStoresTheStreamedReferenceAndItsClockOffsets) {
  const LibLsl& lsl = LibLsl::get();
  // A wand's motion: not periodic as gait is, so that cross-correlation has one answer.
  SimulateOptions wand;
  wand.scenario = "wand";
  wand.duration_s = 12.0;
  wand.seed = 3;
  wand.out_dir = dir_->file("wand");
  const ReferenceTrack file = read_reference_tsv(run_simulate(wand).reference_path);
  RigidBodyOutlet out("mocap-live", file, rate_of(file));
  const double base = lsl.local_clock();
  std::atomic<bool> stop{false};
  std::thread pusher([&] {
    for (std::size_t i = 0; i < file.time_s.size() && !stop; ++i) {
      while (lsl.local_clock() < base + file.time_s[i] && !stop) std::this_thread::sleep_for(std::chrono::milliseconds(1));
      out.push(file, i, base + file.time_s[i]);
    }
  });
  RecordOptions r;
  r.source.simulation = wand;  // the motion of the file streamed
  r.out_path = dir_->file("live.h5");
  r.duration_s = 6.0;
  lsl::ReferenceInletOptions ref;
  ref.stream_name = "mocap-live";
  ref.map = body_map(file);
  ref.correction_interval_s = 60.0;  // one offset for the whole recording
  r.lsl_reference = ref;
  const RecordReport rep = run_record(r);
  stop = true;
  pusher.join();
  ASSERT_TRUE(rep.closed_cleanly) << rep.end_reason;
  for (const auto& w : rep.warnings) ADD_FAILURE() << w;
  ASSERT_EQ(rep.reference_notes.size(), 1u);
  EXPECT_NE(rep.reference_notes[0].find("mocap-live"), std::string::npos);

  const std::optional<SessionLslReference> stored = read_lsl_reference(r.out_path);
  ASSERT_TRUE(stored);
  EXPECT_EQ(stored->stream_name, "mocap-live");
  EXPECT_EQ(stored->source_id, "qtm-test");
  EXPECT_EQ(stored->mapping, lsl::format_rigid_body_map(ref.map));
  ASSERT_FALSE(stored->offset_s.empty());
  EXPECT_GT(stored->samples, 200);
  // The file's reference on the session's clock, from the stored figures alone.
  const double offset = stored->offset_s.front();
  ASSERT_EQ(stored->offset_s.size(), 1u);
  ReferenceTrack expected = file;
  for (double& t : expected.time_s) t += base + offset - stored->session_start_lsl_s;
  const SessionReader reader(r.out_path);
  const SessionData d = reader.read_frame_results();
  const auto want = pair_reference_distances(expected, reader.layout().pair_names, d.time_s);
  int compared = 0;
  for (std::size_t p = 0; p < want.size(); ++p)
    for (std::size_t f = 0; f < d.time_s.size(); ++f) {
      const double got = d.reference_distance_m[p][f];
      // Frames the stream had not covered yet (before its first sample) have none.
      if (!std::isfinite(got)) continue;
      ASSERT_NEAR(got, want[p][f], 1e-6) << reader.layout().pair_names[p] << " frame " << f;
      ++compared;
    }
  EXPECT_GT(compared, static_cast<int>(want.size() * d.time_s.size() / 2));
  // calibrate's session recording takes it as the stored reference, from LSL stamps; the
  // stream started `lead` before the session, so its reference runs that far ahead of
  // the simulator's motion, and the cross-correlation check finds just that.
  const RecordingFields rec = read_session_recording(r.out_path, {}, false);
  EXPECT_TRUE(rec.reference_stored);
  EXPECT_TRUE(rec.reference_from_lsl);
  ASSERT_TRUE(rec.lsl_check) << rec.lsl_check_error;
  const double lead = stored->session_start_lsl_s - base - offset;
  EXPECT_GT(lead, 0.0);
  EXPECT_NEAR(rec.lsl_check->offset_s, lead, 0.003) << "lead " << lead;
  const CalibrateReport cal = calibrate_recordings({&rec}, {}, TrainOptions{}, "fp");
  ASSERT_EQ(cal.alignments.size(), 1u);
  EXPECT_TRUE(cal.alignments[0].from_lsl);
  const std::string text = format_calibrate_report(cal);
  EXPECT_NE(text.find("reference from LSL time stamps; cross-correlation check +"), std::string::npos) << text;
  EXPECT_NE(text.find("disagree by"), std::string::npos) << text;  // more than 10 ms
}

}  // namespace
}  // namespace metrack::io
