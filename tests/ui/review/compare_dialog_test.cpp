// Review's "Compare visits…" (ui/review/compare_dialog.h) against the command
// line: two simulated sessions of one subject at two speeds; the dialog's
// table holds exactly the strings `metrack compare` prints, its cells the
// numbers of `metrack compare --json` (rounded as `metrack gait` shows
// them); the PDF of both (the CLI's --report and the dialog's Save PDF) has
// the comparison page, read back with pdftotext; another subject is refused
// in the dialog with the CLI's message.
#include "ui/review/compare_dialog.h"

#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <qcustomplot.h>
#include <QTableWidget>

#include "io/jobs/record.h"
#include "tests/support/cli_runner.h"
#include "tests/support/temp_dir.h"

namespace metrack::ui {
namespace {

std::string record(const test::TempDir& dir, const std::string& name, double speed,
                   const std::string& subject) {
  io::RecordOptions o;
  o.source.kind = io::SourceKind::kSimulated;
  o.source.fast = true;
  o.source.simulation.scenario = "gait";
  o.source.simulation.speed_m_per_s = speed;
  o.source.simulation.seed = 4;
  o.source.simulation.duration_s = 30.0;
  o.duration_s = 30.0;
  o.raw = false;
  o.metadata.subject = subject;
  o.metadata.task = "treadmill walk";
  o.out_path = dir.file(name);
  EXPECT_TRUE(io::run_record(o).closed_cleanly);
  return o.out_path;
}

std::string pdf_text(const std::string& pdf) {
  const auto r = test::run_program(std::string(METRACK_PDFTOTEXT) + " -layout " + pdf + " -");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  return r.output;
}

TEST(CompareDialog, ShowsTheCliTableAndNumbersAndWritesTheComparisonPage) {
  const test::TempDir dir;
  const std::string a = record(dir, "visit1.h5", 0.8, "P07");
  const std::string b = record(dir, "visit2.h5", 1.3, "P07");
  const std::string json_path = dir.file("cmp.json"), pdf = dir.file("cmp.pdf");
  const auto cli = test::run("compare --session " + a + " --session " + b + " --json " +
                             json_path + " --report " + pdf);
  ASSERT_EQ(cli.exit_code, 0) << cli.output;

  CompareDialog dialog({QString::fromStdString(a), QString::fromStdString(b)});
  ASSERT_TRUE(dialog.compare()) << dialog.status().toStdString();
  const io::CompareResult& r = *dialog.result();
  const QTableWidget* t = dialog.table();
  ASSERT_EQ(t->rowCount(), static_cast<int>(r.table.rows.size()));
  ASSERT_EQ(t->columnCount(), static_cast<int>(r.table.header.size()));
  for (int i = 0; i < t->rowCount(); ++i) {
    std::string line;
    for (int c = 0; c < t->columnCount(); ++c) {
      const std::string cell = t->item(i, c)->text().toStdString();
      EXPECT_EQ(cell, r.table.rows[static_cast<std::size_t>(i)][static_cast<std::size_t>(c)]);
      line += cell + " ";
    }
    // Every row of the dialog is a row the CLI printed (its cells in order).
    std::size_t at = 0;
    for (int c = 0; c < t->columnCount(); ++c) {
      at = cli.output.find(t->item(i, c)->text().toStdString(), at);
      EXPECT_NE(at, std::string::npos) << "row " << i << " cell " << c << ": " << line;
      if (at == std::string::npos) break;
    }
  }
  // The cells' numbers are the CLI JSON's, rounded for display.
  const auto doc = nlohmann::json::parse(std::ifstream(json_path));
  ASSERT_EQ(doc["parameters"].size(), r.rows.size());
  int checked = 0;
  for (int i = 0; i < t->rowCount(); ++i) {
    const std::string parameter = t->item(i, 0)->text().toStdString();
    const std::string leg = t->item(i, 2)->text().toStdString();
    for (const auto& p : doc["parameters"]) {
      if (p["parameter"] != parameter) continue;
      const auto& values = p[leg == "right" ? "right" : "left"];
      const auto& diffs = p[leg == "right" ? "diff_right" : "diff_left"];
      const std::string unit = p["unit"];
      for (int k = 0; k < 2; ++k) {
        const std::string cell = t->item(i, 3 + k)->text().toStdString();
        const std::string want =
            values[k].is_null() ? "n/a" : io::gait_display_number(values[k].get<double>(), unit);
        EXPECT_EQ(cell.substr(0, want.size()), want) << parameter << " " << leg;
      }
      const std::string diff = t->item(i, 5)->text().toStdString();
      const std::string want =
          diffs[1].is_null() ? "n/a" : io::gait_display_number(diffs[1].get<double>(), unit, true);
      EXPECT_EQ(diff.substr(0, want.size()), want) << parameter << " " << leg;
      ++checked;
    }
  }
  EXPECT_EQ(checked, t->rowCount());
  // One overlaid curve per visit and leg.
  EXPECT_EQ(dialog.plot()->graphCount(), 4);

  // The CLI's PDF: the comparison page, then the last visit's report.
  const std::string text = pdf_text(pdf);
  EXPECT_NE(text.find("Visits compared"), std::string::npos) << text;
  EXPECT_NE(text.find("P07"), std::string::npos);
  EXPECT_NE(text.find("No MDC"), std::string::npos);
  EXPECT_NE(text.find("Gait analysis report"), std::string::npos);
  for (const auto& row : r.table.rows)
    if (row[0] == "stride time")
      EXPECT_NE(text.find(row[5].substr(0, row[5].find(' '))), std::string::npos) << row[5];
  // The dialog's Save PDF writes the same pages.
  const std::string saved = dir.file("dialog.pdf");
  ASSERT_TRUE(dialog.savePdf(QString::fromStdString(saved))) << dialog.status().toStdString();
  const std::string saved_text = pdf_text(saved);
  EXPECT_NE(saved_text.find("Visits compared"), std::string::npos);
  // An existing file is refused without force.
  EXPECT_FALSE(dialog.savePdf(QString::fromStdString(saved)));

  // Another subject: refused with the CLI's words.
  const std::string other = record(dir, "other.h5", 1.0, "P08");
  dialog.setSessions({QString::fromStdString(a), QString::fromStdString(other)});
  EXPECT_FALSE(dialog.compare());
  EXPECT_TRUE(dialog.status().contains("\"P08\"")) << dialog.status().toStdString();
  const auto refused = test::run("compare --session " + a + " --session " + other);
  EXPECT_NE(refused.exit_code, 0);
  EXPECT_NE(refused.output.find(dialog.status().toStdString()), std::string::npos)
      << refused.output;
}

}  // namespace
}  // namespace metrack::ui
