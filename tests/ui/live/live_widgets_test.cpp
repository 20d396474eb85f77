// The Live workspace's widgets on their own, offscreen: the distance tiles, the source panel's
// check, the record dialog and the dock layout kept between runs. (The main() with the
// QApplication is in live_workspace_test.cpp.)
#include <cmath>
#include <fstream>
#include <vector>

#include <gtest/gtest.h>
#include <QCheckBox>
#include <QDate>
#include <QDateTime>
#include <QDir>
#include <QDockWidget>
#include <QString>
#include <QTime>

#include "core/pipeline.h"
#include "core/sim/hardware.h"
#include "io/device/device_list.h"
#include "io/session_h5/session_types.h"
#include "tests/support/temp_dir.h"
#include "ui/live/distance_grid.h"
#include "ui/live/live_workspace.h"
#include "ui/live/record_dialog.h"
#include "ui/live/source_panel.h"

namespace {

using metrack::FrameResult;
using metrack::ui::LiveWorkspace;

// A tile's value keeps every digit: 4618.3 cm was shown as "·618.3 cm" (the
// label was sized for three digits before the point).
TEST(DistanceTiles, LargeValuesKeepEveryDigit) {
  const metrack::Rig rig = metrack::sim::default_rig();
  metrack::ui::DistanceGrid grid(rig);
  grid.resize(900, 500);
  grid.show();
  metrack::PipelineOptions po;
  po.input_channel_count = rig.required_input_channels();
  const metrack::FramePipeline pipeline(rig, po);
  metrack::FrameResult r = pipeline.make_result();
  r.window_full = true;
  r.time_s = 1.0;
  const double m[4] = {0.1234, 4.6183, 46.183, 123.44};
  const QString want[4] = {"12.3 cm", "461.8 cm", "4618.3 cm", "123.4 m"};
  for (std::size_t p = 0; p < r.pairs.size(); ++p) {
    r.pairs[p].valid = true;
    r.pairs[p].distance_m = m[p % 4];
  }
  grid.append(r, std::vector<double>(r.pairs.size(), std::nan("")));
  grid.refresh();
  for (int p = 0; p < grid.pairCount(); ++p) {
    EXPECT_EQ(grid.shownText(p), want[p % 4]) << p;
    EXPECT_TRUE(grid.shownTextFits(p)) << grid.shownText(p).toStdString();
  }
}

// The check line keeps the channel counts and the rate apart: a device of two
// inputs has no rate to check with the rig's 18 ("48000 Hz input: needs 18,
// has 2" mixed them).
TEST(SourcePanelCheck, SaysTheChannelCountsAndTheRateApart) {
  const metrack::Rig rig = metrack::sim::default_rig();
  metrack::io::AudioDeviceEntry two;
  two.name = "lab2";
  two.max_input_channels = 2;
  two.max_output_channels = 8;
  two.input_rate_supported = false;
  two.input_note = "needs 18 channels, has 2";
  two.output_rate_supported = true;
  const QString lines = metrack::ui::SourcePanel::checkLines(rig, two).join("\n");
  EXPECT_TRUE(lines.contains("✗ 2 inputs (rig needs 18)")) << lines.toStdString();
  EXPECT_TRUE(lines.contains("✓ 8 outputs (rig needs 6)")) << lines.toStdString();
  EXPECT_TRUE(lines.contains("48000 Hz input: not checked (too few input channels)"))
      << lines.toStdString();
  EXPECT_FALSE(lines.contains("needs 18, has 2")) << lines.toStdString();
  EXPECT_FALSE(lines.contains("Hz input: needs")) << lines.toStdString();
  EXPECT_TRUE(lines.contains("✓ 48000 Hz output")) << lines.toStdString();
}

// ---- record dialog and layout ----------------------------------------------

TEST(StudioRecordDialog, ProposesAUniqueNameAndRefusesExistingFiles) {
  metrack::test::TempDir dir;
  const QString folder = QString::fromStdString(dir.path().string());
  const QDateTime when(QDate(2025, 3, 4), QTime(14, 5, 6));
  EXPECT_EQ(metrack::ui::RecordDialog::proposeName(folder, when), "session-20250304-140506.h5");
  std::ofstream(dir.file("session-20250304-140506.h5")) << "x";
  EXPECT_EQ(metrack::ui::RecordDialog::proposeName(folder, when), "session-20250304-140506-2.h5");

  metrack::ui::RecordDialog dialog(folder);
  EXPECT_TRUE(dialog.problem().isEmpty()) << dialog.problem().toStdString();  // the default is free
  dialog.setFileName("session-20250304-140506");  // ".h5" is added, and that file exists
  EXPECT_TRUE(dialog.problem().contains("already exists")) << dialog.problem().toStdString();
  dialog.setFileName("fresh");
  EXPECT_TRUE(dialog.problem().isEmpty());
  EXPECT_EQ(dialog.path(), QDir(folder).filePath("fresh.h5"));
  dialog.setSubject("  P09 ");
  EXPECT_EQ(dialog.metadata().subject, "P09");
  metrack::ui::RecordDialog elsewhere(folder + "/missing");
  EXPECT_TRUE(elsewhere.problem().contains("does not exist"));
  // The last recording's subject, task and operator come back; the notes do not.
  metrack::io::SessionMetadata last;
  last.subject = "P09";
  last.task = "treadmill 1.0 m/s";
  last.operator_name = "A. Operator";
  last.notes = "first visit";
  metrack::ui::RecordDialog next(folder);
  next.setRemembered(last);
  EXPECT_EQ(next.metadata().subject, "P09");
  EXPECT_EQ(next.metadata().task, "treadmill 1.0 m/s");
  EXPECT_EQ(next.metadata().operator_name, "A. Operator");
  EXPECT_EQ(next.metadata().notes, "");
}

// The data rate of the raw samples: 48 kHz x 4 bytes per channel, the rig's
// 18 channels of a 32-channel device by default, all 32 when asked.
TEST(StudioRecordDialog, SaysTheDataRateOfTheRigsChannelsOrOfAll) {
  metrack::test::TempDir dir;
  metrack::ui::RecordDialog dialog(QString::fromStdString(dir.path().string()));
  dialog.setChannels(metrack::sim::default_rig(), 32);
  EXPECT_TRUE(dialog.dataRateText().startsWith("3.5 MB/s")) << dialog.dataRateText().toStdString();
  EXPECT_TRUE(dialog.dataRateText().contains("18 of the device's 32 channels"))
      << dialog.dataRateText().toStdString();
  EXPECT_FALSE(dialog.allChannels());
  dialog.findChild<QCheckBox*>("recordAllChannels")->setChecked(true);
  EXPECT_TRUE(dialog.allChannels());
  EXPECT_TRUE(dialog.dataRateText().startsWith("6.1 MB/s")) << dialog.dataRateText().toStdString();
  EXPECT_TRUE(dialog.dataRateText().contains("32 of the device's 32"));
}

TEST(StudioLayout, DockLayoutIsKeptBetweenRuns) {
  {
    LiveWorkspace w;
    w.show();
    ASSERT_TRUE(w.dock("logDock")->isVisible());
    w.dock("logDock")->hide();
    w.close();
  }
  LiveWorkspace again;
  again.show();
  EXPECT_FALSE(again.dock("logDock")->isVisible());
  again.dock("logDock")->show();
  again.close();
}

}  // namespace
