// The Review workspace's redraws, as a user sees them (issue 12: "the overview
// redraws in <= 50 ms" for a 1-hour session, 337,500 frames), offscreen at the
// studio's default size: the overview strip of another pair (its envelopes
// from the pyramid, the plot replotted and painted), and the 2 x 4 grid and
// the statistics of another 10 s range (read from the file, decimated,
// replotted, painted). The session (simulated gait, frames only) is recorded
// once and removed at exit.
#include <benchmark/benchmark.h>

#include <QApplication>

#include "tests/bench/bench_session.h"
#include "ui/plots/plot_widget.h"
#include "ui/review/review_workspace.h"

namespace {

const std::string& hour_session() {
  return metrack::bench::bench_session("hour.h5", {.seconds = 3600});
}

metrack::ui::ReviewWorkspace& workspace() {
  static metrack::ui::ReviewWorkspace* ws = [] {
    auto* w = new metrack::ui::ReviewWorkspace;
    w->resize(1600, 1000);
    w->show();
    if (!w->openSession(QString::fromStdString(hour_session())))
      std::abort();  // a benchmark without its session measures nothing
    QApplication::processEvents();
    return w;
  }();
  return *ws;
}

void BM_OverviewRedrawHourSession(benchmark::State& state) {
  auto& ws = workspace();
  int pair = 0;
  for (auto _ : state) {
    pair = (pair + 1) % 8;
    ws.setOverviewPair(pair);
    // The plot replots queued (rpQueuedReplot): run that, then paint it
    // synchronously, as the screen would get it.
    QApplication::processEvents();
    ws.overviewPlot()->repaint();
  }
  state.counters["columns"] = ws.overviewColumns();
}

void BM_RangeRedrawTenSeconds(benchmark::State& state) {
  auto& ws = workspace();
  double from = 0.0;
  for (auto _ : state) {
    from = from > 3500.0 ? 0.0 : from + 317.0;
    ws.setRange(from, from + 10.0);
    QApplication::processEvents();
    ws.repaint();
  }
}

}  // namespace

BENCHMARK(BM_OverviewRedrawHourSession)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_RangeRedrawTenSeconds)->Unit(benchmark::kMillisecond)->UseRealTime();

int main(int argc, char** argv) {
  if (qEnvironmentVariableIsEmpty("QT_QPA_PLATFORM")) qputenv("QT_QPA_PLATFORM", "offscreen");
  QApplication app(argc, argv);
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
