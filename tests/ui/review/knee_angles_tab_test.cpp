// Review's Knee angles tab, offscreen: a static trial and a walk of one
// simulated subject; the tab's curves are `metrack gait --static`'s numbers
// for the same range (the same job, io::run_gait), left red and right blue.
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <QLabel>
#include <QTabWidget>
#include <nlohmann/json.hpp>

#include "io/jobs/gait.h"
#include "io/jobs/record.h"
#include "tests/support/cli_runner.h"
#include "tests/support/temp_dir.h"
#include "ui/plots/plot_widget.h"
#include "ui/review/knee_angles_tab.h"
#include "ui/review/review_colors.h"
#include "ui/review/review_workspace.h"

namespace {

using metrack::gait::Leg;

// The pose needs characterized sensors (rig phases); noise-only hardware, as
// the knee-angle accuracy tests (tests/io/jobs/knee_angles_job_test.cpp).
std::string record(const metrack::test::TempDir& dir, const std::string& scenario,
                   const std::string& task, double seconds) {
  metrack::io::RecordOptions o;
  o.source.kind = metrack::io::SourceKind::kSimulated;
  o.source.fast = true;
  o.source.simulation.scenario = scenario;
  o.source.simulation.seed = 4;
  o.source.simulation.duration_s = seconds;
  o.source.simulation.rig_phases = true;
  o.source.simulation.imperfections = "noise-only";
  o.duration_s = seconds;
  o.raw = false;
  o.metadata.subject = "P01";
  o.metadata.task = task;
  o.out_path = dir.file(task + ".h5");
  EXPECT_TRUE(metrack::io::run_record(o).closed_cleanly);
  return o.out_path;
}

bool same(double a, double b) {
  return a == b || (std::isnan(a) && std::isnan(b));
}

TEST(KneeAnglesTab, ShowsTheNumbersOfMetrackGaitStatic) {
  const metrack::test::TempDir dir;
  const std::string still = record(dir, "stand", "static", 4.0);
  const std::string walk = record(dir, "gait", "walk", 20.0);
  metrack::ui::ReviewWorkspace ws;
  ws.resize(1366, 768);
  ws.show();
  ASSERT_TRUE(ws.openSession(QString::fromStdString(walk))) << ws.lastMessage().toStdString();
  ws.setRange(2.0, 18.0);
  // Without a static trial: a clear message, no curves.
  EXPECT_FALSE(ws.computeKneeAngles());
  metrack::ui::KneeAnglesTab* tab = ws.kneeAnglesTab();
  EXPECT_TRUE(tab->summary()->text().contains("static trial"));
  ws.setStaticTrial(QString::fromStdString(still));
  ASSERT_TRUE(ws.computeKneeAngles()) << ws.lastMessage().toStdString();

  const std::string json = dir.file("cli.json");
  const auto cli = metrack::test::run("gait --session " + walk + " --static " + still +
                                      " --from 2 --to 18 --json " + json);
  ASSERT_EQ(cli.exit_code, 0) << cli.output;
  std::ifstream in(json);
  const nlohmann::json j = nlohmann::json::parse(in);
  for (const Leg leg : metrack::gait::kLegs) {
    const char* name = metrack::gait::to_string(leg);
    SCOPED_TRACE(name);
    const auto& flex = j.at("knee_angles").at("legs").at(name).at("flexion");
    const std::vector<double> mean = tab->stridePlot()->curveValues(tab->meanCurve(leg));
    ASSERT_EQ(mean.size(), flex.at("curve_mean_deg").size());
    ASSERT_EQ(mean.size(), static_cast<std::size_t>(metrack::gait::kCurvePoints));
    for (std::size_t k = 0; k < mean.size(); ++k) {
      const auto& v = flex.at("curve_mean_deg")[k];
      EXPECT_TRUE(same(mean[k], v.is_null() ? NAN : v.get<double>())) << k << " %";
    }
    // A swing peak of tens of degrees, not a flat line.
    double lo = 1e9, hi = -1e9;
    for (const double v : mean) lo = std::min(lo, v), hi = std::max(hi, v);
    EXPECT_GT(hi - lo, 30.0);
    const std::vector<double> trace = tab->tracePlot()->curveValues(tab->traceCurve(leg));
    EXPECT_GT(trace.size(), 1000u);
    // The summary shows the CLI's range of motion, rounded.
    const double rom = flex.at("range_deg").at("mean").get<double>();
    EXPECT_TRUE(tab->summary()->text().contains(QString::number(rom, 'f', 1)))
        << tab->summary()->text().toStdString();
  }
  // Left red, right blue (the gait-report convention).
  EXPECT_EQ(metrack::ui::review_colors::kLeftLeg.red(), 214);
  EXPECT_GT(metrack::ui::review_colors::kRightLeg.blue(),
            metrack::ui::review_colors::kRightLeg.red());

  // Another subject's session as the static trial is refused, by name.
  ws.setStaticTrial(QString::fromStdString(walk));
  EXPECT_FALSE(ws.computeKneeAngles());
  EXPECT_TRUE(tab->summary()->text().contains("not \"static\""))
      << tab->summary()->text().toStdString();
}

}  // namespace
