// `metrack gait` and `metrack export` as a user runs them (issue 12): the
// printed cadence, the JSON and the gait CSV carry the same numbers; the
// distances CSV and a Motion-BIDS folder are written, and refused over
// existing files.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/support/cli_runner.h"
#include "tests/support/files.h"
#include "tests/support/temp_dir.h"

namespace {

using metrack::test::run;

TEST(GaitExportCli, GaitPrintsJsonAndCsvWithTheSameNumbers) {
  const metrack::test::TempDir dir;
  const std::string s = dir.file("walk.h5");
  ASSERT_EQ(run("record --device sim --fast --duration 40 --subject P01 --task walk --out " + s)
                .exit_code,
            0);
  const auto g = run("gait --session " + s + " --json " + dir.file("g.json"));
  ASSERT_EQ(g.exit_code, 0) << g.output;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(g.output, m, std::regex("cadence, both legs: ([0-9.]+) steps/min")))
      << g.output;
  const double printed = std::stod(m[1]);
  const auto doc = nlohmann::json::parse(std::ifstream(dir.file("g.json")));
  EXPECT_EQ(doc["format"], "metrack-gait/1");
  const double cadence = doc["cadence_steps_per_min"].get<double>();
  EXPECT_NEAR(cadence, printed, 0.05);
  // The simulator walks at 1 m/s: a stride of about 1.05 s, ~114 steps/min.
  EXPECT_NEAR(cadence, 114.7, 2.0);
  // The gait CSV: the same cadence, unrounded.
  const auto e = run("export --session " + s + " --gait-csv " + dir.file("g.csv"));
  ASSERT_EQ(e.exit_code, 0) << e.output;
  std::ifstream csv(dir.file("g.csv"));
  std::string line;
  bool found = false;
  while (std::getline(csv, line))
    if (line.rfind("\"cadence, both legs\",steps/min,", 0) == 0) {
      const std::string value =
          line.substr(std::string("\"cadence, both legs\",steps/min,").size());
      EXPECT_DOUBLE_EQ(std::stod(value.substr(0, value.find(','))), cadence) << line;
      found = true;
    }
  EXPECT_TRUE(found);
  // Files stay sacred: the existing --json and CSV are refused without --force.
  const auto again = run("gait --session " + s + " --json " + dir.file("g.json"));
  EXPECT_NE(again.exit_code, 0);
  EXPECT_NE(again.output.find("g.json"), std::string::npos) << again.output;
  EXPECT_NE(run("export --session " + s + " --gait-csv " + dir.file("g.csv")).exit_code, 0);
  // --csv needs one session; --json never replaces the session itself.
  EXPECT_NE(
      run("export --session " + s + " --session " + s + " --csv " + dir.file("x.csv")).exit_code,
      0);
  EXPECT_NE(run("gait --session " + s + " --json " + s + " --force").exit_code, 0);
  EXPECT_TRUE(std::filesystem::exists(s));
}

TEST(GaitExportCli, AFolderOfSessionsBecomesOneBidsDatasetWithStrideEvents) {
  const metrack::test::TempDir dir;
  std::filesystem::create_directories(dir.file("sessions"));
  for (int k = 1; k <= 2; ++k)
    ASSERT_EQ(run("record --device sim --fast --duration 15 --seed " + std::to_string(k) +
                  " --subject P0" + std::to_string(k) + " --task walk --out " +
                  dir.file("sessions/s" + std::to_string(k) + ".h5"))
                  .exit_code,
              0);
  const auto r = run("export --session " + dir.file("sessions") + " --bids " + dir.file("bids") +
                     " --name 'Gait study A' --authors 'Ada Lovelace' 'Alan Turing'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("2 sessions"), std::string::npos) << r.output;
  // The dataset's name and authors (the BIDS validator warns NO_AUTHORS without them).
  const auto description =
      nlohmann::json::parse(metrack::test::file_bytes(dir.file("bids/dataset_description.json")));
  EXPECT_EQ(description["Name"], "Gait study A");
  EXPECT_EQ(description["Authors"], (nlohmann::json{"Ada Lovelace", "Alan Turing"}));
  const std::string events =
      metrack::test::file_bytes(dir.file("bids/sub-P01/ses-1/motion/"
                                         "sub-P01_ses-1_task-walk_events.tsv"));
  EXPECT_NE(events.find("stride left"), std::string::npos) << events;
  EXPECT_NE(events.find("stride right"), std::string::npos) << events;
  // A non-empty folder is refused without --force.
  EXPECT_NE(
      run("export --session " + dir.file("sessions") + " --bids " + dir.file("bids")).exit_code, 0);
}

// `metrack export --report` (a GUI build; the CLI says so otherwise): the
// PDF's text holds the cadence and stride times `metrack gait` prints. The
// gait table prints them rounded, the report (as the CSV) unrounded: each
// report value, rounded as gait rounds it, is the printed one.
TEST(GaitExportCli, ReportPdfHoldsTheGaitParametersGaitPrints) {
  const metrack::test::TempDir dir;
  const std::string s = dir.file("walk.h5");
  ASSERT_EQ(run("record --device sim --fast --duration 40 --subject P01 --task walk --out " + s)
                .exit_code,
            0);
  const std::string pdf = dir.file("r.pdf");
  const auto e = run("export --session " + s + " --report " + pdf);
  if (e.output.find("built without Qt") != std::string::npos) GTEST_SKIP() << e.output;
  ASSERT_EQ(e.exit_code, 0) << e.output;
  EXPECT_TRUE(std::regex_search(e.output, std::regex("wrote .*r\\.pdf: [12] pages"))) << e.output;
  const auto text = metrack::test::run_program("pdftotext -layout " + pdf + " -");
  ASSERT_EQ(text.exit_code, 0) << "pdftotext (poppler-utils): " << text.output;
  EXPECT_NE(text.output.find("P01"), std::string::npos);

  const auto g = run("gait --session " + s);
  ASSERT_EQ(g.exit_code, 0) << g.output;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(g.output, m, std::regex("cadence, both legs: ([0-9.]+) steps/min")))
      << g.output;
  const std::string printed_cadence = m[1];
  ASSERT_TRUE(
      std::regex_search(g.output, m, std::regex("stride time \\(s\\) +([0-9.]+) +([0-9.]+)")))
      << g.output;
  const std::string printed_left = m[1], printed_right = m[2];

  const auto rounded = [](const std::string& v, int decimals) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*f", decimals, std::stod(v));
    return std::string(buf);
  };
  ASSERT_TRUE(std::regex_search(text.output, m,
                                std::regex("cadence, both legs +steps/min +([0-9.]+) +([0-9.]+)")))
      << text.output;
  EXPECT_EQ(rounded(m[1], 1), printed_cadence) << m[1];
  EXPECT_EQ(m[1], m[2]);  // both legs: one value
  ASSERT_TRUE(std::regex_search(text.output, m, std::regex("stride time +s +([0-9.]+) +([0-9.]+)")))
      << text.output;
  EXPECT_EQ(rounded(m[1], 3), printed_left) << m[1];
  EXPECT_EQ(rounded(m[2], 3), printed_right) << m[2];

  // Files stay sacred: the existing PDF without --force, the session always.
  const std::string before = metrack::test::file_bytes(pdf);
  EXPECT_NE(run("export --session " + s + " --report " + pdf).exit_code, 0);
  EXPECT_EQ(metrack::test::file_bytes(pdf), before);
  EXPECT_NE(run("export --session " + s + " --report " + s + " --force").exit_code, 0);
  EXPECT_EQ(run("export --session " + s + " --report " + pdf + " --force").exit_code, 0);
}

}  // namespace

namespace {

// `metrack gait --band` and `metrack compare` as a user runs them (decision
// 0046): the band's marks and sources printed and in the JSON; an unknown band
// refused with the built-in names before any session is read; compare refuses
// one session.
TEST(GaitBandCli, MarksTheParametersAgainstTheBandAndRefusesAnUnknownOne) {
  const metrack::test::TempDir dir;
  const std::string s = dir.file("walk.h5");
  ASSERT_EQ(run("record --device sim --fast --duration 30 --subject P01 --out " + s).exit_code, 0);
  const auto g = run("gait --session " + s + " --band default --json " + dir.file("g.json"));
  ASSERT_EQ(g.exit_code, 0) << g.output;
  EXPECT_NE(g.output.find("normative band \"default\""), std::string::npos) << g.output;
  EXPECT_NE(g.output.find("Terrier"), std::string::npos);
  const auto doc = nlohmann::json::parse(std::ifstream(dir.file("g.json")));
  ASSERT_TRUE(doc.contains("band"));
  EXPECT_EQ(doc["band"]["name"], "default");
  bool stride = false;
  for (const auto& p : doc["band"]["parameters"])
    if (p["parameter"] == "stride time") {
      stride = true;
      EXPECT_DOUBLE_EQ(p["low"].get<double>(), 1.10 - 0.07);
      const double left = doc["legs"]["left"]["stride_time_s"]["mean"].get<double>();
      EXPECT_EQ(p["left"], left < 1.03 ? "below" : left > 1.17 ? "above" : "inside");
    }
  EXPECT_TRUE(stride);
  const auto bad = run("gait --session " + dir.file("missing.h5") + " --band adults");
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.output.find("terrier2011-treadmill"), std::string::npos) << bad.output;
  EXPECT_EQ(bad.output.find("missing.h5"), std::string::npos) << bad.output;
  const auto one = run("compare --session " + s);
  EXPECT_NE(one.exit_code, 0);
  EXPECT_NE(one.output.find("two or more sessions"), std::string::npos) << one.output;
}

}  // namespace
