// SessionWriter -> SessionReader: every dataset and attribute comes back
// exactly; the writer never overwrites; its lifecycle (close idempotent,
// destructor closes, nothing accepted after close) holds.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <hdf5.h>

#include "core/error.h"
#include "io/session_h5/session_format.h"
#include "io/session_h5/session_reader.h"
#include "io/session_h5/session_writer.h"
#include "tests/io/session_h5/session_test_data.h"
#include "tests/support/temp_dir.h"

namespace metrack::io {
namespace {

using namespace metrack::test::session;
using test::TempDir;

// More frames than several chunks (32) and raw samples across several chunks
// (4800), with flushes in between, so chunk boundaries and rewritten partial
// chunks are part of the round trip.
constexpr std::int64_t kFrames = 300;
constexpr int kEvents = 7;

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

// Writes kFrames frames (frame 0..kFrames-1) with raw samples, events and
// flushes every 40 frames; frames with i % 3 == 0 carry no reference.
void write_session(const std::string& path, const SessionLayout& layout) {
  SessionWriter w(path, layout, test_metadata());
  for (std::int64_t i = 0; i < kFrames; ++i) {
    if (layout.raw) {
      const auto raw = raw_block(i * layout.frame_size, layout.frame_size, layout.input_channels);
      w.append_raw(raw.data(), layout.frame_size);
    }
    w.append_frame(make_frame(layout, i, i % 3 != 0).record());
    if (i % 40 == 39) w.flush();
  }
  for (int k = 0; k < kEvents; ++k) w.add_event(0.25 * k, event_label(k));
  EXPECT_EQ(w.frames_written(), kFrames);
  EXPECT_EQ(w.raw_frames_written(), layout.raw ? kFrames * layout.frame_size : 0);
  EXPECT_EQ(w.events_written(), kEvents);
  EXPECT_TRUE(w.close("user stop"));
  EXPECT_EQ(w.close_error(), "");
}

// ---------------------------------------------------------------------------
// Round trip
// ---------------------------------------------------------------------------

TEST(SessionRoundTrip, EveryDatasetAndAttribute) {
  TempDir dir;
  const std::string path = dir.file("s.h5");
  const SessionLayout layout = test_layout();
  write_session(path, layout);

  const SessionReader r(path);
  EXPECT_EQ(r.format(), "metrack-session/1");
  EXPECT_FALSE(r.recovered());
  EXPECT_TRUE(r.closed_cleanly());
  EXPECT_EQ(r.end_reason(), "user stop");
  EXPECT_EQ(r.closed_utc().size(), 24u) << r.closed_utc();  // 2024-05-01T12:34:56.789Z
  EXPECT_EQ(r.created_utc().size(), 24u) << r.created_utc();

  const SessionLayout& l = r.layout();
  EXPECT_EQ(l.sample_rate_hz, 48000.0);
  EXPECT_EQ(l.frame_size, 512);
  EXPECT_EQ(l.input_channels, 16);
  EXPECT_EQ(l.coils, 6);
  EXPECT_EQ(l.pair_names, layout.pair_names);
  EXPECT_TRUE(l.raw);
  EXPECT_EQ(l.rig_json, layout.rig_json);

  const SessionMetadata want = test_metadata();
  const SessionMetadata& m = r.metadata();
  EXPECT_EQ(m.subject, want.subject);
  EXPECT_EQ(m.task, want.task);
  EXPECT_EQ(m.operator_name, want.operator_name);
  EXPECT_EQ(m.notes, want.notes);
  EXPECT_EQ(m.start_time_utc, want.start_time_utc);
  EXPECT_EQ(m.software_version, want.software_version);
  EXPECT_EQ(m.source, want.source);

  ASSERT_EQ(r.frame_count(), kFrames);
  ASSERT_EQ(r.raw_frame_count(), kFrames * 512);
  ASSERT_EQ(r.event_count(), kEvents);

  const SessionData d = r.read_all();
  ASSERT_EQ(d.frame_count(), kFrames);
  ASSERT_TRUE(r.has_pose());
  ASSERT_EQ(d.pose_position_m.size(), static_cast<std::size_t>(layout.pairs()));
  ASSERT_EQ(d.pose_rotation.size(), static_cast<std::size_t>(layout.pairs()));
  // The reference alone (what a replay reads) is the same series, bit for bit.
  const auto references = r.read_reference_distances();
  ASSERT_EQ(references.size(), d.reference_distance_m.size());
  for (std::size_t p = 0; p < references.size(); ++p) {
    ASSERT_EQ(references[p].size(), static_cast<std::size_t>(kFrames));
    for (std::int64_t i = 0; i < kFrames; ++i)
      EXPECT_TRUE(same_bits(references[p][i], d.reference_distance_m[p][i])) << p << " " << i;
  }
  EXPECT_TRUE(d.closed_cleanly);
  EXPECT_FALSE(d.recovered);
  EXPECT_EQ(d.end_reason, "user stop");
  const int P = layout.pairs();
  int nan_distances = 0, nan_references = 0;
  for (std::int64_t i = 0; i < kFrames; ++i) {
    SCOPED_TRACE("frame " + std::to_string(i));
    const TestFrame f = make_frame(layout, i, i % 3 != 0);
    EXPECT_EQ(d.end_sample[i], f.end_sample);
    EXPECT_TRUE(same_bits(d.time_s[i], f.time_s));
    for (int p = 0; p < P; ++p) {
      EXPECT_TRUE(same_bits(d.distance_m[p][i], f.distance[p])) << "pair " << p;
      EXPECT_EQ(d.reason[p][i], f.reason[p]);
      EXPECT_TRUE(same_bits(d.phase_residual_rad[p][i], f.phase[p]));
      const double ref = f.reference.empty() ? std::nan("") : f.reference[p];
      EXPECT_EQ(std::isnan(d.reference_distance_m[p][i]), std::isnan(ref));
      if (!std::isnan(ref)) {
        EXPECT_TRUE(same_bits(d.reference_distance_m[p][i], ref));
      }
      for (int k = 0; k < 9; ++k) {
        EXPECT_TRUE(same_bits(d.field_matrix[p][9 * i + k], f.field[9 * p + k]));
        EXPECT_TRUE(same_bits(d.pose_rotation[p][9 * i + k], f.pose_rotation[9 * p + k]));
      }
      for (int k = 0; k < 3; ++k)
        EXPECT_TRUE(same_bits(d.pose_position_m[p][3 * i + k], f.pose_position[3 * p + k]));
      nan_distances += std::isnan(d.distance_m[p][i]);
      nan_references += std::isnan(d.reference_distance_m[p][i]);
    }
    for (int c = 0; c < layout.coils; ++c) EXPECT_EQ(d.coil_current_a[c][i], f.current[c]);
  }
  // The patterns above really planted NaNs (not a vacuous check).
  EXPECT_GT(nan_distances, 100);
  EXPECT_GT(nan_references, kFrames / 3 * P - 1);

  ASSERT_EQ(d.events.size(), static_cast<std::size_t>(kEvents));
  for (int k = 0; k < kEvents; ++k) {
    EXPECT_EQ(d.events[k], (SessionEvent{0.25 * k, event_label(k)}));
  }

  // Raw samples bit-exact, read in odd-sized blocks across chunk boundaries.
  const std::int64_t N = r.raw_frame_count();
  const auto want_raw = raw_block(0, N, 16);
  std::vector<float> got(want_raw.size(), -7.0f);
  std::int64_t at = 0;
  while (at < N) {
    const std::int64_t n = r.read_raw(at, 3333, got.data() + at * 16);
    ASSERT_GT(n, 0);
    at += n;
  }
  EXPECT_EQ(std::memcmp(got.data(), want_raw.data(), got.size() * sizeof(float)), 0);
}

TEST(SessionRoundTrip, ReadRawClampsAtTheEnd) {
  TempDir dir;
  const std::string path = dir.file("s.h5");
  write_session(path, test_layout());
  const SessionReader r(path);
  const std::int64_t N = r.raw_frame_count();
  std::vector<float> buf(1000 * 16, 42.0f);
  EXPECT_EQ(r.read_raw(N - 10, 1000, buf.data()), 10);
  EXPECT_EQ(buf[9 * 16 + 15], raw_value(N - 1, 15));
  EXPECT_EQ(buf[10 * 16], 42.0f);  // guard value past the rows read is untouched
  EXPECT_EQ(r.read_raw(N, 1000, buf.data()), 0);
  EXPECT_EQ(r.read_raw(N + 5, 1, buf.data()), 0);
  EXPECT_THROW(r.read_raw(-1, 1, buf.data()), Error);
}

TEST(SessionRoundTrip, WithoutRawSamples) {
  TempDir dir;
  const std::string path = dir.file("s.h5");
  const SessionLayout layout = test_layout(/*raw=*/false);
  write_session(path, layout);
  const SessionReader r(path);
  EXPECT_FALSE(r.layout().raw);
  EXPECT_EQ(r.raw_frame_count(), 0);
  EXPECT_EQ(r.frame_count(), kFrames);
  float x = 0;
  EXPECT_THROW(r.read_raw(0, 1, &x), Error);
  SessionWriter w(dir.file("t.h5"), layout, test_metadata());
  EXPECT_THROW(w.append_raw(&x, 1), Error);
}

// /device: the figures given before close come back exactly; a writer told
// nothing leaves "not known" (-1, NaN); a file without the group (written
// before metrack 0.3) is read as before, without device_stats().
TEST(SessionRoundTrip, DeviceStatsComeBackAndOlderFilesHaveNone) {
  TempDir dir;
  const SessionLayout layout = test_layout(/*raw=*/false);
  const std::string given = dir.file("given.h5");
  {
    SessionWriter w(given, layout, test_metadata());
    w.append_frame(make_frame(layout, 0, true).record());
    SessionDeviceStats d;
    d.input_latency_s = 0.0213;
    d.output_latency_s = 0.1;
    d.loopback_offset_samples = 5321.25;
    d.input_overflows = 3;
    d.output_underflows = 7;
    d.dropped_frames = 2;
    w.set_device_stats(d);
    ASSERT_TRUE(w.close("user stop"));
  }
  const SessionReader r(given);
  ASSERT_TRUE(r.device_stats().has_value());
  EXPECT_EQ(r.device_stats()->input_latency_s, 0.0213);
  EXPECT_EQ(r.device_stats()->output_latency_s, 0.1);
  EXPECT_EQ(r.device_stats()->loopback_offset_samples, 5321.25);
  EXPECT_EQ(r.device_stats()->input_overflows, 3);
  EXPECT_EQ(r.device_stats()->output_underflows, 7);
  EXPECT_EQ(r.device_stats()->dropped_frames, 2);

  const std::string untold = dir.file("untold.h5");
  {
    SessionWriter w(untold, layout, test_metadata());
    w.append_frame(make_frame(layout, 0, true).record());
    ASSERT_TRUE(w.close("user stop"));
  }
  {
    const SessionReader u(untold);
    ASSERT_TRUE(u.device_stats().has_value());
    EXPECT_TRUE(std::isnan(u.device_stats()->input_latency_s));
    EXPECT_TRUE(std::isnan(u.device_stats()->output_latency_s));
    EXPECT_EQ(u.device_stats()->input_overflows, -1);
    EXPECT_EQ(u.device_stats()->dropped_frames, -1);
  }

  // An older file: the same session without the group.
  const hid_t f = H5Fopen(untold.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  ASSERT_GE(H5Ldelete(f, session::kDeviceGroup, H5P_DEFAULT), 0);
  H5Fclose(f);
  const SessionReader old(untold);
  EXPECT_FALSE(old.device_stats().has_value());
  EXPECT_EQ(old.frame_count(), 1);
  EXPECT_TRUE(old.closed_cleanly());
}

TEST(SessionRoundTrip, CalibrationTextIsStoredVerbatimAndOnlyWhenGiven) {
  TempDir dir;
  SessionLayout layout = test_layout();
  write_session(dir.file("none.h5"), layout);
  EXPECT_EQ(SessionReader(dir.file("none.h5")).layout().calibration_json, "");
  // Any text, byte for byte (multi-line, non-ASCII, quotes).
  layout.calibration_json =
      "{\n  \"format\": \"metrack-calibration/1\",\n  \"note\": \"\u00b5m \\\" ok\"\n}\n";
  write_session(dir.file("cal.h5"), layout);
  EXPECT_EQ(SessionReader(dir.file("cal.h5")).layout().calibration_json, layout.calibration_json);
}

TEST(SessionRoundTrip, EmptySessionAndLongLabels) {
  TempDir dir;
  const std::string path = dir.file("s.h5");
  // 126 ASCII bytes then a 3-byte character: the 127-byte limit falls inside it.
  const std::string long_label = std::string(126, 'x') + "\xE2\x80\x94" + "tail";
  {
    SessionWriter w(path, test_layout(), {});
    w.add_event(1.5, long_label);
    w.add_event(2.5, "");
    EXPECT_TRUE(w.close("no data"));
  }
  const SessionReader r(path);
  EXPECT_EQ(r.frame_count(), 0);
  EXPECT_EQ(r.raw_frame_count(), 0);
  EXPECT_EQ(r.end_reason(), "no data");
  // Empty metadata: start time and version filled in by the writer.
  EXPECT_EQ(r.metadata().start_time_utc.size(), 24u);
  EXPECT_FALSE(r.metadata().software_version.empty());
  const auto events = r.read_events();
  ASSERT_EQ(events.size(), 2u);
  EXPECT_EQ(events[0].label, std::string(126, 'x'));  // cut before the split character
  EXPECT_EQ(events[1].label, "");
  EXPECT_EQ(r.read_all().frame_count(), 0);
}

// ---------------------------------------------------------------------------
// Never overwrite
// ---------------------------------------------------------------------------

TEST(SessionWriterCreate, NeverOverwritesAnOpenOrClosedSession) {
  TempDir dir;
  const std::string path = dir.file("s.h5");
  SessionWriter first(path, test_layout(), test_metadata());
  first.append_frame(make_frame(test_layout(), 0).record());
  first.flush();
  const std::string while_open =
      test::error_message([&] { SessionWriter second(path, test_layout(), test_metadata()); });
  EXPECT_NE(while_open.find(path), std::string::npos) << while_open;
  EXPECT_NE(while_open.find("exists"), std::string::npos) << while_open;
  // The first writer is unaffected.
  first.append_frame(make_frame(test_layout(), 1).record());
  EXPECT_TRUE(first.close("user stop"));

  const std::string before = slurp(path);
  ASSERT_FALSE(before.empty());
  const std::string after_close =
      test::error_message([&] { SessionWriter third(path, test_layout(), test_metadata()); });
  EXPECT_NE(after_close.find("never overwritten"), std::string::npos) << after_close;
  EXPECT_EQ(slurp(path), before);
  EXPECT_EQ(SessionReader(path).frame_count(), 2);
}

TEST(SessionWriterCreate, RefusesAnyExistingFileAndBadLayouts) {
  TempDir dir;
  const std::string path = dir.file("notes.txt");
  std::ofstream(path) << "precious";
  EXPECT_THROW(SessionWriter(path, test_layout(), {}), Error);
  EXPECT_EQ(slurp(path), "precious");

  SessionLayout no_pairs = test_layout();
  no_pairs.pair_names.clear();
  const std::string msg =
      test::error_message([&] { SessionWriter(dir.file("a.h5"), no_pairs, {}); });
  EXPECT_NE(msg.find("no pairs"), std::string::npos) << msg;
  EXPECT_FALSE(std::filesystem::exists(dir.file("a.h5")));

  const std::string missing_dir =
      test::error_message([&] { SessionWriter(dir.file("no/such/dir/a.h5"), test_layout(), {}); });
  EXPECT_NE(missing_dir.find("cannot create"), std::string::npos) << missing_dir;
}

// ---------------------------------------------------------------------------
// Lifecycle (LabRecorder's finalization checks)
// ---------------------------------------------------------------------------

TEST(SessionWriterLifecycle, SecondCloseIsHarmlessAndKeepsTheFirstReason) {
  TempDir dir;
  const std::string path = dir.file("s.h5");
  SessionWriter w(path, test_layout(), {});
  w.append_frame(make_frame(test_layout(), 0).record());
  EXPECT_TRUE(w.close("user stop"));
  EXPECT_FALSE(w.is_open());
  EXPECT_TRUE(w.close("second reason"));
  EXPECT_EQ(w.end_reason(), "user stop");
  EXPECT_FALSE(w.maybe_flush());
  EXPECT_THROW(w.append_frame(make_frame(test_layout(), 1).record()), Error);
  EXPECT_THROW(w.add_event(0, "late"), Error);
  EXPECT_GT(w.bytes_on_disk(), 0u);
  const SessionReader r(path);
  EXPECT_EQ(r.end_reason(), "user stop");
  EXPECT_EQ(r.frame_count(), 1);
}

TEST(SessionWriterLifecycle, DestructorClosesWithAReason) {
  TempDir dir;
  const std::string path = dir.file("s.h5");
  {
    SessionWriter w(path, test_layout(), {});
    for (int i = 0; i < 5; ++i) w.append_frame(make_frame(test_layout(), i).record());
  }
  const SessionReader r(path);
  EXPECT_TRUE(r.closed_cleanly());
  EXPECT_EQ(r.end_reason().rfind("aborted", 0), 0u) << r.end_reason();
  EXPECT_EQ(r.frame_count(), 5);
}

TEST(SessionWriterLifecycle, WrongFrameShapeThrowsAndNamesTheField) {
  TempDir dir;
  SessionWriter w(dir.file("s.h5"), test_layout(), {});
  TestFrame f = make_frame(test_layout(), 0);
  f.distance.pop_back();
  const std::string msg = test::error_message([&] { w.append_frame(f.record()); });
  EXPECT_NE(msg.find("distance_m has 5 values, the layout needs 6"), std::string::npos) << msg;
  // A rejected frame is not an I/O error: the writer goes on.
  w.append_frame(make_frame(test_layout(), 0).record());
  EXPECT_EQ(w.frames_written(), 1);
  EXPECT_TRUE(w.close("user stop"));
}

TEST(SessionWriterLifecycle, FlushMakesRowsDurableAndCountsThem) {
  TempDir dir;
  SessionWriter w(dir.file("s.h5"), test_layout(), {});
  const auto raw = raw_block(0, 512, 16);
  w.append_raw(raw.data(), 512);
  w.append_frame(make_frame(test_layout(), 0).record());
  EXPECT_EQ(w.frames_flushed(), 0);
  w.flush();
  EXPECT_EQ(w.frames_flushed(), 1);
  EXPECT_EQ(w.raw_frames_flushed(), 512);
  EXPECT_TRUE(w.close("user stop"));
}

// Faster than real time (record --fast, replay) one flush interval holds more
// chunks than the writer's chunk cache. A chunk pushed out of the cache
// before a complete flush reaches the file outside that flush, and a disk
// that fills up then leaves rows the file claims but never received
// (SmallFilesystem.NoHeadroomStillLeavesAReadableFile). So the writer also
// flushes by data: what is written but not flushed stays below what the
// cache holds (12 chunks, io/session_h5/h5_column_writer.cpp), whatever the clock says.
TEST(SessionWriterLifecycle, FasterThanRealTimeItFlushesBeforeItsChunkCacheFills) {
  TempDir dir;
  const SessionLayout layout = test_layout();
  SessionWriter::Options options;
  options.flush_interval = std::chrono::hours(1);  // never by time in this test
  SessionWriter w(dir.file("s.h5"), layout, {}, options);
  const auto raw_chunk =
      static_cast<std::int64_t>(std::lround(session::kRawChunkSeconds * layout.sample_rate_hz));
  constexpr std::int64_t kCacheChunks = 12;
  const std::int64_t frames = 1000;  // ~10 s: 107 raw chunks, 31 frame chunks
  std::int64_t most_raw_unflushed = 0, most_frames_unflushed = 0;
  for (std::int64_t i = 0; i < frames; ++i) {
    const auto raw = raw_block(i * 512, 512, layout.input_channels);
    w.append_raw(raw.data(), 512);
    w.append_frame(make_frame(layout, i).record());
    most_raw_unflushed =
        std::max(most_raw_unflushed, w.raw_frames_written() - w.raw_frames_flushed());
    most_frames_unflushed = std::max(most_frames_unflushed, w.frames_written() - w.frames_flushed());
  }
  EXPECT_GT(w.frames_flushed(), 0) << "nothing was flushed without the clock";
  EXPECT_LT(most_raw_unflushed, kCacheChunks * raw_chunk);
  EXPECT_LT(most_frames_unflushed, kCacheChunks * session::kFrameChunk);
  EXPECT_TRUE(w.close("user stop"));
  const SessionReader r(dir.file("s.h5"));
  EXPECT_EQ(r.frame_count(), frames);
  EXPECT_EQ(r.raw_frame_count(), frames * 512);
}

}  // namespace
}  // namespace metrack::io
