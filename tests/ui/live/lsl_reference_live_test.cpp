// Live with the reference from motion capture (ui/live/lsl_reference_panel.h,
// io/jobs/lsl_reference.h LiveReferenceFeed), offscreen, in a private network namespace
// (tests/support/in_private_netns.sh): a liblsl outlet (node-lsl's liblsl 1.12) publishes
// the simulator's reference as rigid bodies in real time; Live shows its reference and
// the estimates' error in every tile, remembers the mapping for the rig, and refuses a
// mapping that names a body the stream lacks (going on with the source's own reference).
// METRACK_SCREENSHOT=path.png also saves the window at 1366 x 768.
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <thread>

#include <gtest/gtest.h>
#include <QApplication>
#include <QTest>

#include "io/jobs/simulate.h"
#include "io/reference_tsv.h"
#include "tests/io/lsl/liblsl_api.h"
#include "tests/support/qt_wait.h"
#include "tests/support/temp_dir.h"
#include "ui/live/distance_grid.h"
#include "ui/live/live_workspace.h"
#include "ui/live/lsl_reference_panel.h"

namespace {

using metrack::lsl::test::LibLsl;

std::string body_name(std::size_t node) { return "Body" + std::to_string(node + 1); }

// Publishes `track` as rigid bodies (x y z in millimetres, Qualisys' <object> layout) in
// real time from its own thread, stamped base + t, base being when begin() is called (so
// that the stream is there to be resolved before it plays).
class MocapPublisher {
 public:
  MocapPublisher(const char* name, const metrack::ReferenceTrack& track) : track_(track) {
    const LibLsl& lsl = LibLsl::get();
    const double rate = (track.time_s.size() - 1) / (track.time_s.back() - track.time_s.front());
    info_ = lsl.create_streaminfo(name, "MoCap", static_cast<int>(3 * track.nodes.size()), rate,
                                  metrack::lsl::test::cft_float32, "qtm-live-test");
    auto* list = lsl.append_child(lsl.get_desc(info_), "channels");
    const char* types[] = {"PositionX", "PositionY", "PositionZ"};
    for (std::size_t n = 0; n < track.nodes.size(); ++n)
      for (int k = 0; k < 3; ++k) {
        auto* ch = lsl.append_child(list, "channel");
        lsl.append_child_value(ch, "label", (body_name(n) + "_" + "XYZ"[k]).c_str());
        lsl.append_child_value(ch, "object", body_name(n).c_str());
        lsl.append_child_value(ch, "type", types[k]);
        lsl.append_child_value(ch, "unit", "millimeters");
      }
    outlet_ = lsl.create_outlet(info_, 0, 360);
  }
  void begin() {
    base_ = LibLsl::get().local_clock();
    thread_ = std::thread([this] { run(); });
  }
  ~MocapPublisher() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
    LibLsl::get().destroy_outlet(outlet_);
    LibLsl::get().destroy_streaminfo(info_);
  }

 private:
  void run() {
    const LibLsl& lsl = LibLsl::get();
    std::vector<float> v;
    for (std::size_t i = 0; i < track_.time_s.size() && !stop_; ++i) {
      while (lsl.local_clock() < base_ + track_.time_s[i] && !stop_)
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
      v.clear();
      for (const auto& node : track_.positions_m)
        for (int k = 0; k < 3; ++k) v.push_back(static_cast<float>(node[i][k] * 1000.0));
      lsl.push_sample_ftp(outlet_, v.data(), base_ + track_.time_s[i], 1);
    }
  }
  const metrack::ReferenceTrack& track_;
  metrack::lsl::test::lsl_streaminfo info_ = nullptr;
  metrack::lsl::test::lsl_outlet outlet_ = nullptr;
  double base_ = 0.0;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

QString map_of(const metrack::ReferenceTrack& track) {
  QStringList entries;
  for (std::size_t n = 0; n < track.nodes.size(); ++n)
    entries << QString::fromStdString(body_name(n) + "=" + track.nodes[n]);
  return entries.join(",");
}

TEST(LiveLslReference, LiveShowsTheStreamsReferenceAndTheErrorInEveryTile) {
  metrack::test::TempDir dir;
  metrack::io::SimulateOptions s;
  s.duration_s = 20.0;
  s.out_dir = dir.file("sim");
  const metrack::ReferenceTrack track = metrack::io::read_reference_tsv(metrack::io::run_simulate(s).reference_path);
  MocapPublisher mocap("mocap-studio", track);

  metrack::ui::LiveWorkspace w;
  w.resize(1366, 768);
  w.show();
  metrack::ui::LslReferencePanel* panel = w.lslReferencePanel();
  panel->setWanted(true);
  panel->setStream("mocap-studio");
  panel->setMap(map_of(track));
  ASSERT_TRUE(w.start());
  mocap.begin();  // the stream's time 0 about when the simulated rig's is
  ASSERT_NE(w.lslReference(), nullptr);
  metrack::ui::DistanceGrid* grid = w.distanceGrid();
  // Every tile gets a reference with an error once the stream covered its frames.
  ASSERT_TRUE(metrack::test::wait_until(
      [&] {
        for (int p = 0; p < grid->pairCount(); ++p)
          if (!std::isfinite(grid->shownErrorM(p))) return false;
        return true;
      },
      10000));
  QTest::qWait(1500);
  for (int p = 0; p < grid->pairCount(); ++p) {
    // The error is the estimate minus the reference the tile shows beside it.
    EXPECT_TRUE(std::isfinite(grid->shownErrorM(p))) << p;
    EXPECT_LT(std::abs(grid->shownErrorM(p)), 0.1) << p;
  }
  const QString status = panel->findChild<QLabel*>("lslReferenceStatus")->text();
  EXPECT_TRUE(status.startsWith("mocap-studio: ")) << status.toStdString();
  if (const char* shot = std::getenv("METRACK_SCREENSHOT")) {
    EXPECT_TRUE(w.grab().save(shot));
  }
  w.stop();
  // Remembered for the rig (by its fingerprint): an empty mapping is filled in again.
  panel->setMap("");
  ASSERT_TRUE(w.start());
  EXPECT_EQ(panel->map(), map_of(track));
  EXPECT_NE(w.lslReference(), nullptr);
  w.stop();

  // A body the stream lacks: refused with the stream's bodies named; Live runs on.
  panel->setMap("Nobody=A0,Body2=S0");
  ASSERT_TRUE(w.start());
  EXPECT_EQ(w.lslReference(), nullptr);
  const QString refused = panel->findChild<QLabel*>("lslReferenceStatus")->text();
  EXPECT_TRUE(refused.contains("has no rigid body 'Nobody'")) << refused.toStdString();
  w.stop();
}

}  // namespace

// One QApplication, settings kept out of the user's (as live_workspace_test.cpp).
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
