// The studio's LSL toggle (ui/live/lsl_control.h) read by the real liblsl, offscreen and
// in a private network namespace (tests/support/in_private_netns.sh): off by default and
// then nothing resolves; on, Live's simulated rig streams, the status bar names the
// stream and its consumers, a recording's frames arrive with the values the session
// holds and stamps t0 + time_s, and its start, a marked event, a coil alarm and its stop
// arrive as markers on the same clock; the prefix is remembered.
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <QApplication>
#include <QTest>

#include "io/device/sim_device.h"
#include "io/session_h5/session_reader.h"
#include "tests/io/lsl/liblsl_api.h"
#include "tests/support/qt_wait.h"
#include "tests/support/temp_dir.h"
#include "ui/live/live_workspace.h"
#include "ui/live/lsl_control.h"

namespace {

using metrack::lsl::test::LibLsl;
using metrack::test::wait_until;
using metrack::ui::LiveWorkspace;

struct Marker {
  double stamp;
  std::string label;
};

TEST(LslToggle, OffByDefaultThenStreamsLiveAndARecordingAsTheSessionHoldsIt) {
  const LibLsl& lsl = LibLsl::get();
  const metrack::test::TempDir dir;
  LiveWorkspace w;
  w.show();
  metrack::ui::LslControl* control = w.lslControl();
  ASSERT_NE(control, nullptr);
  EXPECT_FALSE(control->enabled());  // off by default
  metrack::io::LslLiveOptions options = control->options();
  options.names.prefix = "studiotest";
  control->setOptions(options);
  ASSERT_TRUE(w.start()) << w.lastError().toStdString();
  QTest::qWait(300);
  EXPECT_FALSE(w.statusText().contains("LSL")) << w.statusText().toStdString();
  metrack::lsl::test::lsl_streaminfo found[4] = {};
  EXPECT_EQ(lsl.resolve_byprop(found, 4, "name", "studiotest-distances", 1, 1.0), 0);

  control->setEnabled(true);
  ASSERT_TRUE(control->streaming());
  ASSERT_EQ(lsl.resolve_byprop(found, 4, "name", "studiotest-distances", 1, 5.0), 1);
  metrack::lsl::test::lsl_streaminfo found_events[4] = {};
  ASSERT_EQ(lsl.resolve_byprop(found_events, 4, "name", "studiotest-events", 1, 5.0), 1);
  EXPECT_EQ(lsl.get_channel_count(found[0]), 8);
  int32_t ec = 0;
  metrack::lsl::test::lsl_inlet events = lsl.create_inlet(found_events[0], 360, 0, 1);
  lsl.open_stream(events, 5.0, &ec);
  metrack::lsl::test::lsl_inlet inlet = lsl.create_inlet(found[0], 360, 0, 1);
  lsl.open_stream(inlet, 5.0, &ec);
  ASSERT_EQ(ec, 0);
  ASSERT_TRUE(wait_until([&] { return w.statusText().contains("LSL: studiotest-distances, 1 consumer"); },
                         5000))
      << w.statusText().toStdString();

  const std::string path = dir.file("lsl.h5");
  metrack::io::SessionMetadata m;
  m.subject = "lsl";
  ASSERT_TRUE(w.startRecording(QString::fromStdString(path), m, false));
  QTest::qWait(1800);
  w.markEvent("heel strike");
  // Coil A1.y (coil 4) silenced in the simulator: the studio's coil alarm.
  auto* sim = dynamic_cast<metrack::io::SimDevice*>(w.device());
  ASSERT_NE(sim, nullptr);
  sim->set_coil_current_scale(4, 0.0);
  ASSERT_TRUE(wait_until([&] { return w.statusText().contains("COIL ALARM"); }, 3000)) << w.statusText().toStdString();
  QTest::qWait(300);
  w.stopRecording();
  sim->set_coil_current_scale(4, 1.0);
  QTest::qWait(300);
  w.stop();

  const metrack::io::SessionReader reader(path);
  const metrack::io::SessionData want = reader.read_all();
  ASSERT_GT(want.frame_count(), 200);
  std::vector<Marker> markers;
  for (;;) {
    char* label = nullptr;
    const double stamp = lsl.pull_sample_str(events, &label, 1, 1.0, &ec);
    if (stamp == 0.0) break;
    markers.push_back({stamp, label});
    lsl.destroy_string(label);
  }
  ASSERT_EQ(markers.size(), 4u);
  EXPECT_EQ(markers[0].label, "session start: lsl.h5");
  EXPECT_EQ(markers[1].label, "heel strike");
  EXPECT_EQ(markers[2].label.rfind("coil alarm: A1.y", 0), 0u) << markers[2].label;
  EXPECT_GT(markers[2].stamp, markers[1].stamp);
  EXPECT_LT(markers[2].stamp, markers[3].stamp);
  EXPECT_EQ(markers[3].label.rfind("session stop: ", 0), 0u) << markers[3].label;
  const double t0 = markers[0].stamp;  // the recording's sample 0 on the LSL clock
  ASSERT_EQ(want.events.size(), 1u);
  EXPECT_NEAR(markers[1].stamp, t0 + want.events[0].time_s, 1e-6);
  const double end_s = static_cast<double>(want.end_sample.back()) / want.layout.sample_rate_hz;
  EXPECT_NEAR(markers[3].stamp, t0 + end_s, 1e-6);

  // Every frame of the session among the samples (before it, the monitoring run's;
  // after it, the next run's), in order, with the session's values bit for bit; found
  // by the last frame's stamp. Stamps: t0 + time_s from 1 s on; before, t0 is still the
  // earliest estimate so far, never below the final one (lsl_live.h).
  std::vector<std::pair<double, std::vector<float>>> samples;
  const int P = want.layout.pairs();
  for (;;) {
    std::vector<float> got(P);
    const double stamp = lsl.pull_sample_f(inlet, got.data(), P, 0.5, &ec);
    if (stamp == 0.0) break;
    samples.emplace_back(stamp, got);
  }
  const std::int64_t F = want.frame_count();
  std::size_t last = samples.size();
  for (std::size_t k = 0; k < samples.size(); ++k)
    if (std::abs(samples[k].first - (t0 + want.time_s[F - 1])) < 1e-6) last = k;
  ASSERT_LT(last, samples.size()) << "the session's last frame did not arrive";
  ASSERT_GE(last + 1, static_cast<std::size_t>(F));
  for (std::int64_t f = 0; f < F; ++f) {
    const auto& [stamp, values] = samples[last + 1 - static_cast<std::size_t>(F - f)];
    const double offset = stamp - want.time_s[f] - t0;
    if (want.time_s[f] >= 1.0)
      EXPECT_NEAR(offset, 0.0, 1e-6) << "frame " << f;
    else
      EXPECT_TRUE(offset > -1e-6 && offset < 0.1) << "frame " << f << ": " << offset;
    for (int p = 0; p < P; ++p) {
      if (want.reason[p][f] == 0)
        EXPECT_EQ(values[p], static_cast<float>(want.distance_m[p][f])) << "frame " << f << " pair " << p;
      else
        EXPECT_TRUE(std::isnan(values[p])) << "frame " << f << " pair " << p;
    }
  }
  lsl.destroy_inlet(inlet);
  lsl.destroy_inlet(events);
  lsl.destroy_streaminfo(found[0]);
  lsl.destroy_streaminfo(found_events[0]);

  // Off: the label goes; the prefix is remembered for the next studio.
  control->setEnabled(false);
  EXPECT_FALSE(control->streaming());
  EXPECT_FALSE(w.statusText().contains("LSL")) << w.statusText().toStdString();
  LiveWorkspace again;
  EXPECT_EQ(again.lslControl()->options().names.prefix, "studiotest");
  EXPECT_FALSE(again.lslControl()->enabled());
}

}  // namespace

int main(int argc, char** argv) {
  if (qEnvironmentVariableIsEmpty("QT_QPA_PLATFORM")) qputenv("QT_QPA_PLATFORM", "offscreen");
  metrack::test::TempDir config;
  qputenv("XDG_CONFIG_HOME", QByteArray::fromStdString(config.path().string()));
  QApplication application(argc, argv);
  QApplication::setOrganizationName("metrack-test");
  QApplication::setApplicationName("metrack-studio-lsl-test");
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
