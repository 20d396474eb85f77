// The clinician report's PDF (issue 12, ui/report/): written from a recorded
// simulated gait session and read back by poppler's own tools (pdftotext,
// pdfinfo; packaging/install-deps.sh installs poppler-utils): its text holds
// the subject and every gait value of the gait CSV, rounded as `metrack gait`
// prints it (cm with 2 decimals, s with 3, ...), it has
// one or two A4 portrait pages; the file rules hold (an existing PDF refused
// without force and left as it was, the session never replaced); and the
// curve plot's pixels are red for the left leg and blue for the right.
// Offscreen (the main below).
#include <algorithm>
#include <clocale>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include <sys/wait.h>

#include <gtest/gtest.h>
#include <QApplication>
#include <QImage>
#include <QLabel>
#include <QPainter>

#include "core/error.h"
#include "io/export/clinician_report.h"
#include "io/export/csv_export.h"
#include "io/jobs/gait.h"
#include "tests/support/files.h"
#include "tests/support/sim_session.h"
#include "tests/support/temp_dir.h"
#include "ui/report/report_preview_dialog.h"
#include "ui/report/report_renderer.h"

namespace {

using metrack::io::ClinicianReport;
using metrack::test::file_bytes;

struct ProgramResult {
  int exit_code = -1;
  std::string output;  // stdout and stderr
};

// A poppler tool, through the shell (tests/support/cli_runner.h runs the
// metrack CLI, which this program does not know).
ProgramResult run_program(const std::string& command_line) {
  ProgramResult r;
  FILE* p = popen((command_line + " 2>&1").c_str(), "r");
  if (!p) return r;
  char buf[4096];
  while (std::fgets(buf, sizeof buf, p)) r.output += buf;
  const int status = pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

// Pixels of a mean curve's colour that the page at 150 dpi must show in the
// plot: a 1.6 pt line over ~430 pt of width is ~3 px x ~900 px; a tenth of
// that is there whatever the antialiasing does to the edges.
constexpr int kMinCurvePixels = 250;
constexpr int kPageWidthPx = 1240;  // A4 at 150 dpi

const std::string& walk_session() {
  static const metrack::test::TempDir dir;
  static const std::string path = [] {
    const std::string p = dir.file("walk.h5");
    const auto r = metrack::test::record_sim_session({.path = p,
                                                      .seconds = 30,
                                                      .subject = "P07",
                                                      .task = "treadmill walk",
                                                      .operator_name = "A. Operator"});
    EXPECT_TRUE(r.closed_cleanly) << r.end_reason;
    return p;
  }();
  return path;
}

const ClinicianReport& walk_report() {
  static const ClinicianReport r =
      metrack::io::build_clinician_report({.session_path = walk_session()});
  return r;
}

std::string pdf_text(const std::string& pdf) {
  const auto r = run_program(std::string(METRACK_PDFTOTEXT) + " -layout '" + pdf + "' -");
  EXPECT_EQ(r.exit_code, 0) << "pdftotext (poppler-utils) missing or failed: " << r.output;
  return r.output;
}

bool reddish(QRgb c) {
  return qRed(c) > 180 && qGreen(c) < 90 && qBlue(c) < 90;
}
bool bluish(QRgb c) {
  return qBlue(c) > 160 && qRed(c) < 90 && qGreen(c) < 130;
}

// Counts pixels of the first page's curve plot data area that pass `test`.
template <typename Test>
int curve_pixels(const ClinicianReport& report, Test test) {
  const int h = static_cast<int>(kPageWidthPx * metrack::ui::kA4HeightPt / metrack::ui::kA4WidthPt);
  QImage image(kPageWidthPx, h, QImage::Format_RGB32);
  image.fill(Qt::white);
  QPainter painter(&image);
  metrack::ui::paint_report_page(painter, QRectF(0, 0, image.width(), image.height()), report, 0);
  painter.end();
  const QRect area =
      metrack::ui::report_curve_plot_rect(QRectF(0, 0, image.width(), image.height()))
          .toAlignedRect()
          .intersected(image.rect());
  int n = 0;
  for (int y = area.top(); y <= area.bottom(); ++y)
    for (int x = area.left(); x <= area.right(); ++x) n += test(image.pixel(x, y)) ? 1 : 0;
  return n;
}

TEST(ClinicianReportPdf, TextHoldsTheSubjectAndEveryGaitValueAsTheCsvHasThem) {
  const metrack::test::TempDir dir;
  const std::string pdf = dir.file("report.pdf");
  metrack::ui::write_report_pdf(walk_report(), pdf, false);
  ASSERT_TRUE(std::filesystem::exists(pdf));
  EXPECT_EQ(file_bytes(pdf).substr(0, 5), "%PDF-");
  const std::string text = pdf_text(pdf);
  EXPECT_NE(text.find("P07"), std::string::npos) << text;
  EXPECT_NE(text.find("treadmill walk"), std::string::npos);
  EXPECT_NE(text.find("A. Operator"), std::string::npos);
  EXPECT_NE(text.find("left"), std::string::npos);
  EXPECT_NE(text.find("right"), std::string::npos);
  // The table the gait CSV holds (written here by the CSV writer itself and
  // read back), value by value: left, right and SI of every parameter, each
  // rounded here as `metrack gait` prints it (distances in cm with 2
  // decimals, s with 3, % with 2, steps/min with 1, counts with none, SI
  // signed with 2), in the C locale whatever the user's.
  std::setlocale(LC_NUMERIC, "C");
  metrack::io::GaitOptions g;
  g.session_path = walk_session();
  const auto table = metrack::io::gait_parameter_table(metrack::io::run_gait(g));
  const std::string csv_path = dir.file("gait.csv");
  metrack::io::write_csv_table(csv_path, table.header, table.rows);
  std::ifstream csv(csv_path);
  std::string line;
  std::getline(csv, line);  // header
  int values = 0;
  while (std::getline(csv, line)) {
    // The last four fields: unit, left, right, SI (a parameter's name may be quoted).
    std::vector<std::string> fields;  // SI, right, left, unit
    std::size_t end = line.size();
    for (int k = 0; k < 4; ++k) {
      const std::size_t comma = line.rfind(',', end - 1);
      fields.push_back(line.substr(comma + 1, end - comma - 1));
      end = comma;
    }
    const std::string& unit = fields[3];
    const double scale = unit == "m" ? 100.0 : 1.0;
    const int decimals = unit == "m" ? 2 : unit == "s" ? 3 : unit == "%" ? 2 : unit.empty() ? 0 : 1;
    const auto shown = [](const std::string& v, double k, int dec, bool sign) {
      if (v == "n/a") return v;
      char buf[64];
      std::snprintf(buf, sizeof buf, sign ? "%+.*f" : "%.*f", dec, k * std::stod(v));
      return std::string(buf);
    };
    for (const std::string& v :
         {shown(fields[2], scale, decimals, false), shown(fields[1], scale, decimals, false),
          shown(fields[0], 1.0, 2, true)}) {
      EXPECT_NE(text.find(v), std::string::npos) << "value " << v << " of row " << line;
      values += v != "n/a" ? 1 : 0;
    }
  }
  EXPECT_GE(values, 20);  // a real table, not one of n/a
  // The cadence as the CSV has it, and its row's name.
  EXPECT_NE(text.find("cadence, both legs"), std::string::npos);
  // The band, named beside the table and cited on page 2 (decision 0046).
  EXPECT_NE(text.find("Band \u201cdefault\u201d"), std::string::npos) << text;
  EXPECT_NE(text.find("1.030 to 1.170"), std::string::npos);
  EXPECT_NE(text.find("Terrier"), std::string::npos);
}

// Page 1 of an uncalibrated session says so beside the numbers: the line
// "uncalibrated: not comparable" and a dagger on every distance row (the
// knee-pair range of motion among them), none on the timing rows; page 2's
// definitions state the rule.
TEST(ClinicianReportPdf, PageOneMarksUncalibratedDistancesNotComparable) {
  const metrack::test::TempDir dir;
  const std::string pdf = dir.file("report.pdf");
  metrack::ui::write_report_pdf(walk_report(), pdf, false);
  const auto page1 =
      run_program(std::string(METRACK_PDFTOTEXT) + " -layout -f 1 -l 1 '" + pdf + "' -");
  ASSERT_EQ(page1.exit_code, 0) << page1.output;
  const std::string& text = page1.output;
  EXPECT_NE(text.find("uncalibrated: not comparable"), std::string::npos) << text;
  const auto line_of = [&text](const std::string& start) {
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);) {
      const auto p = line.find_first_not_of(' ');
      if (p != std::string::npos && line.compare(p, start.size(), start) == 0) return line;
    }
    return std::string();
  };
  const std::string dagger = "\u2020";
  for (const std::string row :
       {"knee-pair range of motion", "knee-pair distance min", "knee-pair distance max"}) {
    const std::string line = line_of(row);
    ASSERT_FALSE(line.empty()) << row << " not on page 1:\n" << text;
    EXPECT_NE(line.find(row + " " + dagger), std::string::npos) << line;
  }
  for (const std::string row : {"stride time", "cadence", "step time"}) {
    const std::string line = line_of(row);
    ASSERT_FALSE(line.empty()) << row << " not on page 1:\n" << text;
    EXPECT_EQ(line.find(dagger), std::string::npos) << line;
  }
  const std::string all = pdf_text(pdf);
  EXPECT_NE(all.find("Calibration rule"), std::string::npos) << all;
}

TEST(ClinicianReportPdf, OneOrTwoA4PortraitPages) {
  const metrack::test::TempDir dir;
  const std::string pdf = dir.file("report.pdf");
  metrack::ui::write_report_pdf(walk_report(), pdf, false);
  const auto info = run_program(std::string(METRACK_PDFINFO) + " '" + pdf + "'");
  ASSERT_EQ(info.exit_code, 0) << info.output;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(info.output, m, std::regex("Pages:\\s+([0-9]+)"))) << info.output;
  const int pages = std::stoi(m[1]);
  EXPECT_GE(pages, 1);
  EXPECT_LE(pages, 2);
  EXPECT_EQ(pages, metrack::ui::report_page_count(walk_report()));
  // A4 is 595.28 x 841.89 pt; portrait: the width is the short side.
  EXPECT_TRUE(std::regex_search(
      info.output, std::regex("Page size:\\s+595(\\.[0-9]+)? x 84[12](\\.[0-9]+)? pts")))
      << info.output;
  EXPECT_NE(info.output.find("Creator:"), std::string::npos);
  EXPECT_NE(info.output.find("metrack"), std::string::npos) << info.output;
  EXPECT_NE(info.output.find("Gait analysis report"), std::string::npos) << info.output;
}

TEST(ClinicianReportPdf, AnExistingFileIsRefusedWithoutForceAndLeftAsItWas) {
  const metrack::test::TempDir dir;
  const std::string pdf = dir.file("old.pdf");
  std::ofstream(pdf, std::ios::binary) << "the user's own file";
  const std::string msg = metrack::test::error_message(
      [&] { metrack::ui::write_report_pdf(walk_report(), pdf, false); });
  EXPECT_NE(msg.find(pdf), std::string::npos) << msg;
  EXPECT_EQ(file_bytes(pdf), "the user's own file");
  // Forced, it is replaced, and no temporary file is left beside it.
  metrack::ui::write_report_pdf(walk_report(), pdf, true);
  EXPECT_EQ(file_bytes(pdf).substr(0, 5), "%PDF-");
  int files = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir.path())) ++files;
  EXPECT_EQ(files, 1);
  // Not a PDF name: refused, nothing written.
  EXPECT_THROW(metrack::ui::write_report_pdf(walk_report(), dir.file("r.txt"), false),
               metrack::Error);
  EXPECT_FALSE(std::filesystem::exists(dir.file("r.txt")));
}

TEST(ClinicianReportPdf, TheSessionIsNeverReplaced) {
  const std::string before = file_bytes(walk_session());
  EXPECT_THROW(metrack::ui::write_report_pdf(walk_report(), walk_session(), true), metrack::Error);
  EXPECT_EQ(file_bytes(walk_session()), before);
  // Nor a session that happens to be named .pdf (the rule, not the name).
  const metrack::test::TempDir dir;
  const std::string odd = dir.file("session.pdf");
  std::filesystem::copy_file(walk_session(), odd);
  const ClinicianReport r = metrack::io::build_clinician_report({.session_path = odd});
  const std::string msg =
      metrack::test::error_message([&] { metrack::ui::write_report_pdf(r, odd, true); });
  EXPECT_NE(msg.find(odd), std::string::npos) << msg;
  EXPECT_EQ(file_bytes(odd), before);
}

TEST(ClinicianReportPdf, LeftCurveIsRedRightCurveIsBlue) {
  const ClinicianReport& r = walk_report();
  ASSERT_EQ(r.curves.size(), 2u);
  EXPECT_GT(curve_pixels(r, reddish), kMinCurvePixels);
  EXPECT_GT(curve_pixels(r, bluish), kMinCurvePixels);
  // Which is which: without the right leg's curve no blue is left, and
  // without the left leg's no red.
  ClinicianReport left_only = r, right_only = r;
  left_only.curves.pop_back();
  right_only.curves.erase(right_only.curves.begin());
  EXPECT_GT(curve_pixels(left_only, reddish), kMinCurvePixels);
  EXPECT_EQ(curve_pixels(left_only, bluish), 0);
  EXPECT_GT(curve_pixels(right_only, bluish), kMinCurvePixels);
  EXPECT_EQ(curve_pixels(right_only, reddish), 0);
}

// With a static trial the knee flexion curves are the main figure, in place
// of the distance curves (which stay in the report's data): a report whose
// flexion has only the left leg shows no blue although both distance curves
// are there.
TEST(ClinicianReportPdf, KneeFlexionCurvesReplaceTheDistanceCurves) {
  ClinicianReport r = walk_report();
  ASSERT_EQ(r.curves.size(), 2u);
  r.static_trial = "static.h5";
  for (const char* leg : {"left", "right"}) {
    metrack::io::ReportAngleCurve c{leg, 20, {}, {}, 55.0};
    const double peak = std::string(leg) == "left" ? 60.0 : 75.0;  // apart: neither hides the other
    for (int k = 0; k < 101; ++k) {
      const double d = (k - peak) / 12.0;
      c.mean_deg.push_back(5.0 + 55.0 * std::exp(-d * d));
      c.sd_deg.push_back(2.0);
    }
    r.knee_flexion.push_back(c);
  }
  EXPECT_GT(curve_pixels(r, reddish), kMinCurvePixels);
  EXPECT_GT(curve_pixels(r, bluish), kMinCurvePixels);
  ClinicianReport left_only = r;
  left_only.knee_flexion.pop_back();
  EXPECT_GT(curve_pixels(left_only, reddish), kMinCurvePixels);
  EXPECT_EQ(curve_pixels(left_only, bluish), 0);
  const metrack::test::TempDir dir;
  const std::string pdf = dir.file("knee.pdf");
  metrack::ui::write_report_pdf(r, pdf, false);
  const std::string text = pdf_text(pdf);
  // (pdftotext gives the "fl" ligature of the font as one character.)
  EXPECT_NE(text.find("exion over the stride"), std::string::npos) << text;
  EXPECT_EQ(text.find("Knee-pair distance over the stride"), std::string::npos);
  EXPECT_NE(text.find("static.h5"), std::string::npos);
}

TEST(ClinicianReportPreview, ShowsThePagesAndSaves) {
  const metrack::test::TempDir dir;
  metrack::ui::ReportPreviewDialog dialog(walk_report());
  dialog.show();
  EXPECT_EQ(dialog.pageCount(), metrack::ui::report_page_count(walk_report()));
  for (int i = 0; i < dialog.pageCount(); ++i) {
    const auto* page = dialog.findChild<QLabel*>(QString("reportPage%1").arg(i));
    ASSERT_NE(page, nullptr) << i;
    EXPECT_FALSE(page->pixmap().isNull());
  }
  const QString pdf = QString::fromStdString(dir.file("preview.pdf"));
  ASSERT_TRUE(dialog.savePdf(pdf, false)) << dialog.lastMessage().toStdString();
  EXPECT_TRUE(dialog.lastMessage().contains("preview.pdf"));
  EXPECT_NE(pdf_text(pdf.toStdString()).find("P07"), std::string::npos);
  // Again without force: refused, said, the file kept.
  const std::string first = file_bytes(pdf.toStdString());
  EXPECT_FALSE(dialog.savePdf(pdf, false));
  EXPECT_TRUE(dialog.lastMessage().contains("preview.pdf")) << dialog.lastMessage().toStdString();
  EXPECT_EQ(file_bytes(pdf.toStdString()), first);
  // The session, forced or not: refused.
  EXPECT_FALSE(dialog.savePdf(QString::fromStdString(walk_session()), true));
  dialog.close();
}

}  // namespace

// One QApplication for the program (the plots are QCustomPlot widgets),
// offscreen unless a platform is asked for, as tests/ui/live/live_workspace_test.cpp.
int main(int argc, char** argv) {
  if (qEnvironmentVariableIsEmpty("QT_QPA_PLATFORM")) qputenv("QT_QPA_PLATFORM", "offscreen");
  QApplication application(argc, argv);
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
