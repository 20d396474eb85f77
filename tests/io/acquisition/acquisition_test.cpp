// The one acquisition path (io/acquisition/acquisition.h), finalized as
// LabRecorder's tests finalize a recording: a second stop is harmless, an
// asynchronous stop never blocks its caller, the file reads back complete
// after stop, and the end of a source closes its recording with the reason.
#include "io/acquisition/acquisition.h"

#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include <gtest/gtest.h>

#include "io/session_h5/session_reader.h"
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
  a.request_stop();  // nothing to stop: harmless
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

}  // namespace
}  // namespace metrack::io
