// The study workflow (examples/study/Snakefile, issue 13) run by Snakemake as a
// user runs it, locally, on a small study of simulated recordings: every output,
// the summary's figures, the Motion-BIDS dataset, and Snakemake's rerun decisions.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/support/cli_runner.h"
#include "tests/support/files.h"
#include "tests/support/temp_dir.h"

namespace {

namespace fs = std::filesystem;
using metrack::test::run;
using metrack::test::run_program;

std::string quoted(const std::string& s) {
  return "'" + s + "'";
}

std::vector<std::vector<std::string>> read_tsv(const std::string& path) {
  std::vector<std::vector<std::string>> rows;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, '\t')) cells.push_back(cell);
    rows.push_back(cells);
  }
  return rows;
}

// The "mean MAE X cm" of a saved `metrack evaluate` output.
double evaluated_mean_mae_cm(const std::string& path) {
  const std::string text = metrack::test::file_bytes(path);
  std::smatch m;
  if (!std::regex_search(text, m, std::regex("mean MAE ([0-9.]+) cm, max MAE"))) return -1;
  return std::stod(m[1]);
}

TEST(StudyWorkflow, RunsLocallyOnASmallSimulatedStudy) {
  const std::string snakemake = METRACK_SNAKEMAKE;
  ASSERT_TRUE(snakemake.find("NOTFOUND") == std::string::npos && fs::exists(snakemake))
      << "snakemake is not installed (found at configure time: '" << snakemake
      << "'): run packaging/install-deps.sh (Debian's snakemake), then re-run cmake";
  const std::string snakefile = std::string(METRACK_SOURCE_DIR) + "/examples/study/Snakefile";
  ASSERT_TRUE(fs::exists(snakefile)) << snakefile;

  const metrack::test::TempDir dir;
  const auto t0 = std::chrono::steady_clock::now();
  // Three 8 s gait recordings of one simulated rig (rig seed 1, default hardware
  // imperfections), as `metrack simulate --out` writes them.
  const std::vector<std::pair<std::string, int>> recordings = {
      {"train1", 1}, {"train2", 2}, {"val1", 3}};
  for (const auto& [name, seed] : recordings) {
    const auto s =
        run("simulate --scenario gait --duration 8 --imperfections default --seed " +
            std::to_string(seed) + " --out " + quoted(dir.file("study/recordings/" + name)));
    ASSERT_EQ(s.exit_code, 0) << s.output;
  }
  // One rig for the study: the three recordings' rig.json are the same file.
  const std::string rig = metrack::test::file_bytes(dir.file("study/recordings/train1/rig.json"));
  for (const auto& [name, seed] : recordings)
    ASSERT_EQ(metrack::test::file_bytes(dir.file("study/recordings/" + name + "/rig.json")), rig);
  fs::copy_file(dir.file("study/recordings/train1/rig.json"), dir.file("study/rig.json"));

  // The report needs a metrack built with Qt: ask the binary.
  const auto probe = run("export --session " + quoted(dir.file("none.h5")) + " --report " +
                         quoted(dir.file("none.pdf")));
  const bool report = probe.output.find("built without Qt") == std::string::npos;

  // Snakemake's caches stay inside the test's folder.
  const std::string smk = "XDG_CACHE_HOME=" + quoted(dir.file("cache")) + " " + quoted(snakemake) +
                          " --snakefile " + quoted(snakefile) + " --directory " +
                          quoted(dir.path().string()) +
                          " --nocolor --cores 2 --config metrack=" + quoted(METRACK_CLI) +
                          " study_dir=study report=" + (report ? "true" : "false");

  // A dry run lists the jobs and writes nothing.
  const auto dry = run_program(smk + " -n");
  ASSERT_EQ(dry.exit_code, 0) << dry.output;
  std::map<std::string, int> jobs = {{"process_uncalibrated", 3},
                                     {"calibrate", 1},
                                     {"process_calibrated", 3},
                                     {"evaluate", 6},
                                     {"session", 3},
                                     {"export_csv", 3},
                                     {"export_gait_csv", 3},
                                     {"export_bids", 1},
                                     {"summary", 1}};
  if (report) jobs["export_report"] = 3;
  for (const auto& [rule, count] : jobs)
    EXPECT_TRUE(
        std::regex_search(dry.output, std::regex("\n" + rule + " +" + std::to_string(count) + " ")))
        << rule << " x" << count << " in\n"
        << dry.output;
  const int total = 28 - (report ? 0 : 3);
  EXPECT_TRUE(std::regex_search(dry.output, std::regex("\ntotal +" + std::to_string(total) + " ")))
      << dry.output;
  EXPECT_FALSE(fs::exists(dir.file("results")));

  // The run.
  const auto t1 = std::chrono::steady_clock::now();
  const auto r = run_program(smk + " -q");
  const double run_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::printf("snakemake run: %.1f s\n", run_s);

  std::vector<std::string> expected = {"results/calibration.json", "results/calibration.txt",
                                       "results/summary.tsv", "results/bids/participants.tsv",
                                       "results/bids/dataset_description.json"};
  for (const auto& [name, seed] : recordings) {
    for (const char* f : {"distances.tsv", "distances-calibrated.tsv", "evaluate-uncalibrated.txt",
                          "evaluate-calibrated.txt", "session.h5", "distances.csv", "gait.csv"})
      expected.push_back("results/" + name + "/" + f);
    if (report) expected.push_back("results/" + name + "/report.pdf");
  }
  for (const auto& f : expected) EXPECT_TRUE(fs::exists(dir.file(f))) << f;
  // Nothing written beside results/ (Snakemake's own .snakemake aside) or into the study.
  for (const auto& e : fs::directory_iterator(dir.path())) {
    const std::string n = e.path().filename().string();
    EXPECT_TRUE(n == "study" || n == "results" || n == ".snakemake" || n == "cache" ||
                n == "none.h5" || n == "none.pdf")
        << n;
  }
  int study_files = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir.file("study")))
    study_files += e.is_regular_file();
  EXPECT_EQ(study_files, 10);  // 3 x (raw.wav, reference.tsv, rig.json) + rig.json

  // The calibration trained on the two training recordings only, with LM.
  const auto cal = nlohmann::json::parse(std::ifstream(dir.file("results/calibration.json")));
  EXPECT_EQ(cal["format"], "metrack-calibration/1");
  EXPECT_EQ(cal["method"], "lm");
  ASSERT_EQ(cal["training"].size(), 2u) << cal["training"].dump();
  EXPECT_NE(cal["training"].dump().find("train1"), std::string::npos);
  EXPECT_NE(cal["training"].dump().find("train2"), std::string::npos);
  EXPECT_EQ(cal["training"].dump().find("val1"), std::string::npos);

  // The summary: one row per recording, its figures those evaluate printed.
  const auto rows = read_tsv(dir.file("results/summary.tsv"));
  ASSERT_EQ(rows.size(), 4u) << metrack::test::file_bytes(dir.file("results/summary.tsv"));
  std::map<std::string, int> col;
  for (std::size_t c = 0; c < rows[0].size(); ++c) col[rows[0][c]] = static_cast<int>(c);
  for (const char* c :
       {"recording", "role", "pairs", "mean_mae_uncalibrated_cm", "mean_mae_calibrated_cm"})
    ASSERT_TRUE(col.count(c)) << c;
  std::map<std::string, std::vector<std::string>> by_name;
  for (std::size_t i = 1; i < rows.size(); ++i) {
    ASSERT_EQ(rows[i].size(), rows[0].size());
    by_name[rows[i][col["recording"]]] = rows[i];
  }
  ASSERT_EQ(by_name.size(), 3u);
  for (const auto& [name, seed] : recordings) {
    ASSERT_TRUE(by_name.count(name)) << name;
    const auto& row = by_name[name];
    EXPECT_EQ(row[col["role"]], name == "val1" ? "validate" : "train");
    EXPECT_EQ(row[col["pairs"]], "8");
    EXPECT_DOUBLE_EQ(
        std::stod(row[col["mean_mae_uncalibrated_cm"]]),
        evaluated_mean_mae_cm(dir.file("results/" + name + "/evaluate-uncalibrated.txt")));
    EXPECT_DOUBLE_EQ(
        std::stod(row[col["mean_mae_calibrated_cm"]]),
        evaluated_mean_mae_cm(dir.file("results/" + name + "/evaluate-calibrated.txt")));
  }
  // The simulated hardware's biases (tilts, coil constants, sensor responses) put
  // the uncalibrated validation MAE near 1 cm (README: 1.077 cm on 20 s
  // sessions); they are what the 27 weights remove, so calibrated is well below.
  const double before = std::stod(by_name["val1"][col["mean_mae_uncalibrated_cm"]]);
  const double after = std::stod(by_name["val1"][col["mean_mae_calibrated_cm"]]);
  EXPECT_GT(before, 0.7);
  EXPECT_LT(before, 1.5);
  EXPECT_LT(after, 0.6 * before) << before << " -> " << after;
  std::printf("validation mean MAE %.3f cm -> %.3f cm\n", before, after);
  std::printf("%s", metrack::test::file_bytes(dir.file("results/summary.tsv")).c_str());

  // The BIDS dataset: the three sessions' ME motion files.
  int motion = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir.file("results/bids")))
    motion += e.path().filename().string().ends_with("_tracksys-me_motion.tsv");
  EXPECT_EQ(motion, 3);
  for (const auto& [name, seed] : recordings)
    EXPECT_TRUE(fs::is_directory(dir.file("results/bids/sub-" + name + "/ses-1/motion"))) << name;

  // A second run has nothing to do and touches nothing.
  const auto summary_time = fs::last_write_time(dir.file("results/summary.tsv"));
  const auto again = run_program(smk);
  ASSERT_EQ(again.exit_code, 0) << again.output;
  EXPECT_NE(again.output.find("Nothing to be done"), std::string::npos) << again.output;
  EXPECT_EQ(fs::last_write_time(dir.file("results/summary.tsv")), summary_time);

  // A changed validation reference reruns that recording's evaluations and exports,
  // never the calibration, which it did not train.
  fs::last_write_time(dir.file("study/recordings/val1/reference.tsv"),
                      fs::file_time_type::clock::now());
  const auto changed = run_program(smk + " -n");
  ASSERT_EQ(changed.exit_code, 0) << changed.output;
  EXPECT_TRUE(std::regex_search(changed.output, std::regex("\nevaluate +2 "))) << changed.output;
  EXPECT_TRUE(std::regex_search(changed.output, std::regex("\nsession +1 "))) << changed.output;
  EXPECT_EQ(changed.output.find("\ncalibrate "), std::string::npos) << changed.output;
  EXPECT_EQ(changed.output.find("\nprocess_calibrated "), std::string::npos) << changed.output;

  const double total_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("whole test: %.1f s\n", total_s);
}

}  // namespace
