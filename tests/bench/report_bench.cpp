// The clinician report (issue 12) of a 10-minute simulated gait session
// (56,250 frames of 8 pairs, no raw samples): building its data
// (io::build_clinician_report: the gait analysis and the windowed reads of
// the quality figures and the trace) and writing its PDF
// (ui::write_report_pdf: two pages, two QCustomPlot plots, through
// io::OutputFile), timed separately. The session is recorded once into a
// temporary folder that is removed at exit.
//
// The report's screenshots (resources/screenshots/report-page-*.png) are made
// by packaging/make-report-screenshots.sh: it records a 60 s session at
// 1.0 m/s, then runs
//   metrack export --session walk.h5 --report report.pdf
//   pdftoppm -png -r 80 report.pdf resources/screenshots/report-page
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include <unistd.h>

#include <QApplication>

#include "io/export/clinician_report.h"
#include "tests/support/sim_session.h"
#include "ui/report/report_renderer.h"

namespace {

constexpr double kSessionSeconds = 600.0;

const std::filesystem::path& bench_dir() {
  static const std::filesystem::path dir = [] {
    const auto d = std::filesystem::temp_directory_path() /
                   ("metrack-bench-report-" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

const std::string& ten_minute_session() {
  static const std::string path = [] {
    const std::string out = (bench_dir() / "walk-10min.h5").string();
    metrack::test::record_sim_session(
        {.path = out, .seconds = kSessionSeconds, .subject = "P01", .task = "treadmill walk"});
    return out;
  }();
  return path;
}

void BM_BuildClinicianReport10Min(benchmark::State& state) {
  const std::string& path = ten_minute_session();
  std::int64_t frames = 0;
  for (auto _ : state) {
    const metrack::io::ClinicianReport r =
        metrack::io::build_clinician_report({.session_path = path});
    frames = r.frames;
    benchmark::DoNotOptimize(frames);
  }
  state.counters["frames"] = static_cast<double>(frames);
}

void BM_WriteReportPdf(benchmark::State& state) {
  const metrack::io::ClinicianReport r =
      metrack::io::build_clinician_report({.session_path = ten_minute_session()});
  const std::string out = (bench_dir() / "report.pdf").string();
  for (auto _ : state) metrack::ui::write_report_pdf(r, out, true);
  state.counters["bytes"] = static_cast<double>(std::filesystem::file_size(out));
  state.counters["pages"] = metrack::ui::report_page_count(r);
}

}  // namespace

BENCHMARK(BM_BuildClinicianReport10Min)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_WriteReportPdf)->Unit(benchmark::kMillisecond)->UseRealTime();

// A QApplication for the plots (QCustomPlot widgets), off screen.
int main(int argc, char** argv) {
  if (qEnvironmentVariableIsEmpty("QT_QPA_PLATFORM")) qputenv("QT_QPA_PLATFORM", "offscreen");
  QApplication app(argc, argv);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  std::error_code ec;
  std::filesystem::remove_all(bench_dir(), ec);
  return 0;
}
