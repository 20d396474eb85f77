// GUI wiring (offscreen): a result of the engine reaches every pair's tile.
#include <cmath>

#include <QApplication>
#include <QTest>
#include <gtest/gtest.h>

#include "ui/main_window.h"

namespace {

void app() { ASSERT_NE(QApplication::instance(), nullptr); }

TEST(MainWindow, SimulatedRigFillsEveryPairTile) {
  app();
  metrack::ui::MainWindow w;
  w.show();
  w.stop();  // drive time by hand
  w.advance(2.0);
  auto* grid = w.distanceGrid();
  ASSERT_EQ(grid->pairCount(), 8);
  const auto& last = w.lastResult();
  ASSERT_TRUE(last.window_full);
  for (int p = 0; p < 8; ++p) {
    EXPECT_GT(grid->plottedPoints(p), 150) << p;  // ~2 s at 93.75 Hz
    ASSERT_TRUE(last.pairs[p].valid);
    EXPECT_NEAR(grid->shownDistanceM(p), last.pairs[p].distance_m, 1e-3) << p;
  }
}

TEST(MainWindow, LiveTimerAdvancesTheSource) {
  app();
  metrack::ui::MainWindow w;
  w.show();
  w.start();
  QTest::qWait(400);
  EXPECT_GT(w.source()->time_s(), 0.1);
  w.stop();
}

}  // namespace

// One QApplication for the whole program, destroyed before Qt's own statics
// (a function-local static one crashes at exit).
int main(int argc, char** argv) {
  // GUI tests run without a display unless one is asked for explicitly.
  if (qEnvironmentVariableIsEmpty("QT_QPA_PLATFORM")) qputenv("QT_QPA_PLATFORM", "offscreen");
  QApplication application(argc, argv);
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
