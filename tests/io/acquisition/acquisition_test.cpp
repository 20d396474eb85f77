// The one acquisition path (io/acquisition/acquisition.h), finalized as
// LabRecorder's tests finalize a recording: a second stop is harmless, an
// asynchronous stop never blocks its caller, the file reads back complete
// after stop, and the end of a source closes its recording with the reason.
#include "io/acquisition/acquisition.h"

#include <fcntl.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <thread>

#include <gtest/gtest.h>

#include "core/error.h"
#include "core/sim/hardware.h"
#include "io/record/session_record.h"
#include "io/session_h5/session_reader.h"
#include "tests/support/files.h"
#include "tests/support/temp_dir.h"

namespace metrack::io {
namespace {

SourceOptions simulated(bool fast) {
  SourceOptions o;
  o.kind = SourceKind::kSimulated;
  o.fast = fast;
  return o;
}

// Polls until it reports something (or 10 s pass).
AcquisitionEvent wait_for_event(Acquisition& a) {
  for (int k = 0; k < 1000; ++k) {
    const AcquisitionEvent ev = a.poll();
    if (ev.kind != AcquisitionEvent::Kind::kNone) return ev;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return {};
}

TEST(Acquisition, StopIsHarmlessTwiceAndBeforeAnyStart) {
  Acquisition a;
  a.stop();
  a.open(simulated(true), "");
  a.stop();
  a.start();
  EXPECT_TRUE(a.running());
  a.stop();
  a.stop();
  EXPECT_FALSE(a.running());
  EXPECT_EQ(a.poll().kind, AcquisitionEvent::Kind::kNone);
}

TEST(Acquisition, AnAsynchronousStopReturnsAtOnceAndClosesTheSession) {
  test::TempDir dir;
  Acquisition a;
  a.open(simulated(false), "");  // real time: the stop must fade out and close the file
  RecordingRequest r;
  r.path = dir.file("s.h5");
  r.metadata.subject = "P01";
  a.start_recording(r);
  std::this_thread::sleep_for(std::chrono::milliseconds(600));
  a.request_stop();
  EXPECT_TRUE(a.stopping());  // the caller goes on while the engine stops
  EXPECT_TRUE(a.recording());
  const AcquisitionEvent ev = wait_for_event(a);
  ASSERT_EQ(ev.kind, AcquisitionEvent::Kind::kStopped);
  EXPECT_FALSE(a.stopping());
  EXPECT_FALSE(a.recording());
  ASSERT_TRUE(ev.recording.has_value());
  EXPECT_TRUE(ev.recording->closed_cleanly);
  EXPECT_GT(ev.recording->frames, 20);
  const SessionReader reader(r.path);
  EXPECT_TRUE(reader.closed_cleanly());
  EXPECT_EQ(reader.frame_count(), ev.recording->frames);
  EXPECT_EQ(reader.metadata().subject, "P01");
  EXPECT_EQ(reader.metadata().source, a.source().label);
  a.request_stop();  // nothing to stop: harmless, and nothing to report later
  EXPECT_FALSE(a.stopping());
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_EQ(a.poll().kind, AcquisitionEvent::Kind::kNone);
}

TEST(Acquisition, ALiveSourceRunsOnBetweenRecordingsAndAReplayDoesNot) {
  test::TempDir dir;
  Acquisition a;
  a.open(simulated(true), "");
  a.start();
  RecordingRequest r;
  r.path = dir.file("one.h5");
  r.duration_s = 0.5;
  a.start_recording(r);
  const AcquisitionEvent ended = wait_for_event(a);  // the set duration ends it
  ASSERT_EQ(ended.kind, AcquisitionEvent::Kind::kEnded) << ended.message;
  ASSERT_TRUE(ended.recording.has_value());
  EXPECT_EQ(ended.recording->end_reason, "duration reached");
  EXPECT_EQ(ended.recording->frames, 47);  // round(0.5 x 93.75)
  // Another recording, stopped by hand: the simulated rig goes on afterwards.
  a.start();
  r.path = dir.file("two.h5");
  r.duration_s = 0;
  a.start_recording(r);
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  const RecordingSummary two = a.stop_recording();
  EXPECT_TRUE(two.closed_cleanly);
  EXPECT_TRUE(a.running());
  a.stop();
  // A replay of that session ends with its file and is not restarted.
  SourceOptions replay;
  replay.kind = SourceKind::kReplay;
  replay.replay_path = dir.file("one.h5");
  a.open(replay, "");
  r.path = dir.file("three.h5");
  a.start_recording(r);
  const AcquisitionEvent end = wait_for_event(a);
  ASSERT_EQ(end.kind, AcquisitionEvent::Kind::kEnded);
  ASSERT_TRUE(end.recording.has_value());
  EXPECT_EQ(end.recording->frames, 47);
  EXPECT_FALSE(a.running());
}

// The studio's "play from here": a session replayed from part-way gives the
// frames the recording holds for the same times (its own calibration, the
// carriers at the recording's sample index, a pre-roll for the window and the
// equalizer), and starts there rather than at the beginning. Such a replay
// cannot be recorded (a session starts at its first sample).
TEST(Acquisition, AReplayFromPartWayGivesTheRecordedFrames) {
  test::TempDir dir;
  Acquisition a;
  a.open(simulated(true), "");
  RecordingRequest r;
  r.path = dir.file("walk.h5");
  r.duration_s = 4.0;
  a.start_recording(r);
  ASSERT_EQ(wait_for_event(a).kind, AcquisitionEvent::Kind::kEnded);
  a.stop();
  const SessionReader recorded(r.path);
  const SessionWindow truth = recorded.read_frames(0, recorded.frame_count());

  SourceOptions replay;
  replay.kind = SourceKind::kReplay;
  replay.replay_path = r.path;
  replay.real_time = true;  // paced, so that no result is dropped for this consumer
  replay.replay_from_s = 3.0;
  a.open(replay, "");
  EXPECT_GT(a.source().first_sample, 0);
  RecordingRequest again;
  again.path = dir.file("again.h5");
  EXPECT_NE(test::error_message([&] { a.start_recording(again); }).find("part-way"),
            std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(again.path));
  a.start();
  std::vector<FrameResult> got;
  for (int k = 0; k < 400 && a.running(); ++k) {
    a.engine()->poll_results(
        [&](const FrameResult& f, const std::vector<double>&) { got.push_back(f); });
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  a.engine()->poll_results(
      [&](const FrameResult& f, const std::vector<double>&) { got.push_back(f); });
  a.stop();
  ASSERT_FALSE(got.empty());
  EXPECT_GT(got.front().time_s, 2.5);  // it started near 3 s, not at 0
  int compared = 0;
  for (const FrameResult& f : got) {
    if (f.time_s < 3.0) continue;
    const std::int64_t k = f.end / 512 - 1;  // frame k ends at (k + 1) x 512
    ASSERT_LT(k, static_cast<std::int64_t>(truth.time_s.size()));
    ASSERT_DOUBLE_EQ(f.time_s, truth.time_s[k]);
    for (std::size_t p = 0; p < f.pairs.size(); ++p) {
      ASSERT_EQ(f.pairs[p].valid, std::isfinite(truth.distance_m[p][k])) << p << " at " << f.time_s;
      if (f.pairs[p].valid) {
        EXPECT_NEAR(f.pairs[p].distance_m, truth.distance_m[p][k], 1e-9) << p << " at " << f.time_s;
      }
    }
    ++compared;
  }
  EXPECT_GE(compared, 90);  // ~1 s at 93.75 Hz
}

TEST(Acquisition, ARefusedRecordingLeavesTheSourceRunningAndTheFileAlone) {
  test::TempDir dir;
  const std::string taken = dir.file("taken.h5");
  { std::ofstream(taken) << "a file"; }
  Acquisition a;
  a.open(simulated(true), "");
  a.start();
  RecordingRequest r;
  r.path = taken;
  EXPECT_NE(test::error_message([&] { a.start_recording(r); }).find("never overwrites a recording"),
            std::string::npos);
  EXPECT_TRUE(a.running());
  EXPECT_FALSE(a.recording());
  EXPECT_EQ(std::filesystem::file_size(taken), 6u);
  a.stop();
}

// Another program (a second `record` into the same name) creates the file
// between the recording's check of the name and its first frame: the
// recording writes nothing, leaves that file as it is and says so; it never
// reports the other's file as its own.
TEST(SessionRecordTarget, AFileThatAppearsAfterTheCheckIsLeftAloneAndNothingIsWritten) {
  test::TempDir dir;
  const std::string path = dir.file("s.h5");
  SessionRecordTarget target(path, sim::default_rig(), 18);  // the name is free now
  { std::ofstream(path) << "another recorder's file"; }
  std::vector<float> raw(512 * 18, 0.0f);
  const FrameResult result;  // never looked at: the file cannot be created
  EXPECT_THROW(target.write(raw.data(), 512, 18, result, {}), Error);
  EXPECT_THROW(target.write(raw.data(), 512, 18, result, {}), Error);
  target.close("stopped");
  EXPECT_FALSE(target.created());
  EXPECT_FALSE(target.closed_cleanly());
  EXPECT_EQ(target.frames_in_file(), 0);
  EXPECT_NE(target.create_error().find("exists"), std::string::npos) << target.create_error();
  EXPECT_EQ(test::file_bytes(path), "another recorder's file");
}

TEST(Acquisition, ARecordingWhoseFileAppearedMeanwhileSaysItCreatedNothing) {
  // The simulated rig in real time: its first frame comes ~11 ms after the
  // start, the file is created then. Placing a file first may lose that race
  // on a loaded machine; then try again under another name.
  test::TempDir dir;
  for (int attempt = 0; attempt < 10; ++attempt) {
    const std::string path = dir.file("s" + std::to_string(attempt) + ".h5");
    Acquisition a;
    a.open(simulated(false), "");
    RecordingRequest r;
    r.path = path;
    r.duration_s = 1.0;
    a.start_recording(r);
    const int fd = ::open(path.c_str(), O_CREAT | O_EXCL | O_WRONLY, 0644);
    if (fd < 0) {  // the recorder was first: a normal recording
      a.stop();
      EXPECT_TRUE(a.last_recording()->created);
      continue;
    }
    ASSERT_EQ(::write(fd, "theirs", 6), 6);
    ::close(fd);
    wait_for_event(a);  // the recording fails at its first frame
    a.stop();
    const RecordingSummary& s = *a.last_recording();
    EXPECT_FALSE(s.created);
    EXPECT_FALSE(s.closed_cleanly);
    EXPECT_EQ(s.frames, 0);
    EXPECT_EQ(s.bytes, 0u);
    EXPECT_NE(s.close_error.find("exists"), std::string::npos) << s.close_error;
    EXPECT_EQ(test::file_bytes(path), "theirs");
    return;
  }
  ADD_FAILURE() << "the recorder created its file first in every attempt";
}

}  // namespace
}  // namespace metrack::io
