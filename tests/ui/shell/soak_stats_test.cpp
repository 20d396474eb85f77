// metrack-studio --stats (issue 14's studio soak): the census counts what a
// long-running GUI must keep flat, and the stats file never replaces a file.
#include "ui/shell/soak_stats.h"

#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <QTimer>
#include <QWidget>

#include "tests/support/temp_dir.h"

namespace {

using metrack::ui::census_objects;

TEST(SoakStats, TheCensusCountsEveryObjectAndEveryRunningTimer) {
  const auto before = census_objects();
  auto* top = new QWidget;  // a top-level window
  auto* child = new QObject(top);
  auto* timer = new QTimer(child);
  const auto with = census_objects();
  EXPECT_EQ(with.objects, before.objects + 3);
  EXPECT_EQ(with.active_timers, before.active_timers);
  timer->start(1000);
  child->startTimer(500);  // a bare QObject timer counts too
  EXPECT_EQ(census_objects().active_timers, before.active_timers + 2);
  timer->stop();
  EXPECT_EQ(census_objects().active_timers, before.active_timers + 1);
  delete top;
  const auto after = census_objects();
  EXPECT_EQ(after.objects, before.objects);
  EXPECT_EQ(after.active_timers, before.active_timers);
}

TEST(SoakStats, WritesAHeaderAndOneLinePerSampleAndNeverReplacesAFile) {
  metrack::test::TempDir dir;
  const std::string path = dir.file("stats.tsv");
  {
    metrack::ui::SoakStats stats(QString::fromStdString(path), 60'000);
    ASSERT_TRUE(stats.ok());
    stats.sample();
    stats.sample();
  }
  std::ifstream in(path);
  std::string header, line;
  std::getline(in, header);
  EXPECT_EQ(header, "elapsed_s\trss_kb\tcpu_s\tqobjects\tactive_timers");
  int lines = 0;
  while (std::getline(in, line)) {
    ++lines;
    std::istringstream row(line);
    double elapsed = -1, rss = -1, cpu = -1, objects = -1, timers = -1;
    row >> elapsed >> rss >> cpu >> objects >> timers;
    EXPECT_GE(elapsed, 0.0);
    EXPECT_GT(rss, 1000.0) << "kB of a Qt process";
    EXPECT_GE(cpu, 0.0);
    EXPECT_GE(objects, 1.0);  // the application object
    EXPECT_GE(timers, 0.0);
  }
  EXPECT_EQ(lines, 2);

  const std::string text = [&] {
    std::ifstream f(path);
    return std::string(std::istreambuf_iterator<char>(f), {});
  }();
  metrack::ui::SoakStats again(QString::fromStdString(path), 60'000);
  EXPECT_FALSE(again.ok());
  again.sample();
  std::ifstream f(path);
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(f), {}), text) << "the file was changed";
}

}  // namespace
