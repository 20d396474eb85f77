// The Live workspace's "Check wiring…" button on the simulated source: the dialog runs the
// job `metrack check-wiring` runs and shows its numbers (the same, for the same seed), its
// verdict and its lines; the report it saves is the CLI's JSON and never replaces a file.
#include <gtest/gtest.h>

#include <QPushButton>
#include <QTableWidget>
#include <QTest>

#include <cmath>
#include <fstream>
#include <iterator>

#include "io/jobs/check_wiring.h"
#include "tests/support/qt_wait.h"
#include "tests/support/temp_dir.h"
#include "ui/live/live_workspace.h"
#include "ui/live/source_panel.h"
#include "ui/live/wiring_dialog.h"

namespace {

using metrack::test::wait_until;
using metrack::ui::LiveWorkspace;
using metrack::ui::SourcePanel;
using metrack::ui::WiringDialog;

TEST(WiringDialog, TheButtonOnTheSimulatedSourceShowsTheJobsResult) {
  LiveWorkspace w;
  w.show();
  auto* panel = w.findChild<SourcePanel*>();
  ASSERT_NE(panel, nullptr);
  auto* button = panel->findChild<QPushButton*>("checkWiring");
  ASSERT_NE(button, nullptr);
  ASSERT_TRUE(button->isEnabled());
  QTest::mouseClick(button, Qt::LeftButton);
  WiringDialog* dialog = panel->wiringDialog();
  ASSERT_NE(dialog, nullptr);
  ASSERT_TRUE(wait_until([&] { return dialog->done(); }, 60000));
  ASSERT_TRUE(dialog->result().has_value()) << dialog->summary().toStdString();
  EXPECT_TRUE(dialog->summary().startsWith("The wiring agrees with the rig"))
      << dialog->summary().toStdString();

  // The CLI's job on the same source gives the same numbers.
  metrack::io::CheckWiringOptions o;
  o.source = panel->options();
  const auto cli = metrack::io::check_wiring(o, {});
  const auto& shown = dialog->result()->report;
  ASSERT_EQ(shown.outputs.size(), cli.report.outputs.size());
  auto* table = dialog->findChild<QTableWidget*>("wiringTable");
  ASSERT_NE(table, nullptr);
  ASSERT_EQ(table->rowCount(), static_cast<int>(cli.report.outputs.size()));
  for (std::size_t k = 0; k < cli.report.outputs.size(); ++k) {
    const auto& o_cli = cli.report.outputs[k];
    EXPECT_EQ(shown.outputs[k].level_dbfs, o_cli.level_dbfs) << k;
    const double shunt_db = o_cli.level_dbfs[static_cast<std::size_t>(o_cli.probe.shunt_input)];
    EXPECT_EQ(table->item(static_cast<int>(k), 0)->text().toStdString(), o_cli.probe.coil_name);
    EXPECT_NEAR(table->item(static_cast<int>(k), 3)->text().toDouble(), shunt_db, 0.05) << k;
    EXPECT_EQ(table->item(static_cast<int>(k), 5)->text(), "as the rig says") << k;
  }
  const auto lines = cli.report.lines();
  for (const auto& line : lines)
    EXPECT_TRUE(dialog->reportText().contains(QString::fromStdString(line))) << line;

  // Saved: the CLI's JSON; a second save to the same name is refused, the file kept.
  metrack::test::TempDir dir;
  const QString path = QString::fromStdString(dir.file("wiring.json"));
  ASSERT_TRUE(dialog->saveReport(path));
  auto read = [&] {
    std::ifstream f(path.toStdString());
    return std::string(std::istreambuf_iterator<char>(f), {});
  };
  const std::string saved = read();
  EXPECT_EQ(saved, metrack::io::wiring_report_json(*dialog->result()));
  EXPECT_FALSE(dialog->saveReport(path));
  EXPECT_EQ(read(), saved);
  dialog->accept();
}

TEST(WiringDialog, TheButtonIsOffWhileTheSourceRunsAndForAReplay) {
  LiveWorkspace w;
  w.show();
  auto* panel = w.findChild<SourcePanel*>();
  auto* button = panel->findChild<QPushButton*>("checkWiring");
  ASSERT_TRUE(w.start()) << w.lastError().toStdString();
  EXPECT_FALSE(button->isEnabled());
  w.stop();
  EXPECT_TRUE(button->isEnabled());
  panel->setKind(SourcePanel::kReplay);
  EXPECT_FALSE(button->isEnabled());
}

}  // namespace
