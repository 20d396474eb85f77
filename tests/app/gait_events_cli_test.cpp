// `metrack gait-events` as a user runs it: edits listed, applied by `metrack gait`, undone;
// bad edits (an unknown leg, a time outside the session or no number, no event there)
// refused with exit status 1 and one message naming the value, the sidecar left as it was.
#include <fstream>
#include <regex>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/support/cli_runner.h"
#include "tests/support/files.h"
#include "tests/support/temp_dir.h"

namespace {

using metrack::test::run;

TEST(GaitEventsCli, EditsAreListedAppliedByGaitAndUndone) {
  const metrack::test::TempDir dir;
  const std::string s = dir.file("walk.h5");
  ASSERT_EQ(run("record --device sim --fast --duration 20 --out " + s).exit_code, 0);
  const std::string recorded = metrack::test::file_bytes(s);
  const std::string ge = "gait-events --session " + s + " ";
  const auto list = run(ge + "list --events");
  ASSERT_EQ(list.exit_code, 0) << list.output;
  EXPECT_NE(list.output.find("0 stride event edits"), std::string::npos) << list.output;
  // The 8th left event, as listed.
  const std::string out = list.output;
  const auto left = out.find("left: ");
  ASSERT_NE(left, std::string::npos);
  std::string rest = out.substr(left);
  std::vector<double> events;
  const std::regex number("\n  ([0-9]+\\.[0-9]+)");
  for (auto it = std::sregex_iterator(rest.begin(), rest.end(), number);
       it != std::sregex_iterator() && events.size() < 10; ++it)
    events.push_back(std::stod((*it)[1]));
  ASSERT_EQ(events.size(), 10u);

  // Bad edits: exit 1, a message naming the value, no sidecar written.
  const auto leg = run(ge + "delete --leg middle --at " + std::to_string(events[7]));
  EXPECT_EQ(leg.exit_code, 1);
  EXPECT_NE(leg.output.find("leg \"middle\" is neither left nor right"), std::string::npos)
      << leg.output;
  const auto late = run(ge + "add --leg left --at 99");
  EXPECT_EQ(late.exit_code, 1);
  EXPECT_NE(late.output.find("99.000 s is outside the session"), std::string::npos) << late.output;
  EXPECT_NE(run(ge + "add --leg left --at nan").exit_code, 0);
  const double between = 0.5 * (events[2] + events[3]);
  const auto none = run(ge + "delete --leg left --at " + std::to_string(between));
  EXPECT_EQ(none.exit_code, 1);
  EXPECT_NE(none.output.find("no left stride event within 0.100 s"), std::string::npos)
      << none.output;
  const auto clash = run(ge + "add --leg left --at " + std::to_string(events[4] + 0.05));
  EXPECT_EQ(clash.exit_code, 1);
  EXPECT_NE(clash.output.find("within 0.100 s of the event at"), std::string::npos) << clash.output;
  EXPECT_FALSE(std::ifstream(s + ".stride-edits.json").good());

  // One deleted: gait says so and has one left event fewer.
  ASSERT_EQ(run(ge + "delete --leg left --at " + std::to_string(events[7] + 0.03)).exit_code, 0);
  const auto g = run("gait --session " + s + " --json " + dir.file("g.json"));
  ASSERT_EQ(g.exit_code, 0) << g.output;
  EXPECT_NE(g.output.find("stride events edited by hand: 1 (left: 1 deleted)"), std::string::npos)
      << g.output;
  const auto doc = nlohmann::json::parse(std::ifstream(dir.file("g.json")));
  EXPECT_EQ(doc["stride_events_edited"]["applied"], 1);
  EXPECT_EQ(doc["legs"]["left"]["event_times_s"].size() + 1,
            doc["legs"]["left"]["detected_event_times_s"].size());
  const auto detected = run("gait --session " + s + " --detected");
  EXPECT_EQ(detected.output.find("edited by hand"), std::string::npos) << detected.output;
  // Undone: no edits kept.
  ASSERT_EQ(run(ge + "undo").exit_code, 0);
  EXPECT_NE(run(ge + "list").output.find("0 stride event edits"), std::string::npos);
  EXPECT_EQ(metrack::test::file_bytes(s), recorded);  // the recording never changed
}

}  // namespace
