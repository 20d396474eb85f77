// `metrack lsl list` and `metrack stream` as a user runs them, in a private network
// namespace (tests/support/in_private_netns.sh): the list shows an outlet of this
// process, and a replayed session arrives whole at metrack's own inlet.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <future>
#include <string>

#include "core/error.h"
#include "io/lsl/inlet.h"
#include "io/lsl/outlet.h"
#include "io/lsl/resolver.h"
#include "io/session_h5/session_reader.h"
#include "tests/support/cli_runner.h"
#include "tests/support/sim_session.h"
#include "tests/support/temp_dir.h"

namespace metrack {
namespace {

TEST(LslCli, ListShowsAStreamsNameTypeChannelsRateHostAndSourceId) {
  lsl::StreamInfo info;
  info.name = "cli-listed";
  info.type = "EMG";
  info.channel_count = 7;
  info.nominal_srate_hz = 2048.0;
  info.source_id = "emg-amp-42";
  lsl::Server server({info}, lsl::NetworkOptions{});
  const test::CommandResult r = test::run("lsl list --timeout 1");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  const std::string row = "cli-listed\tEMG\t7\t2048\t" + server.outlet(0).info().hostname + "\temg-amp-42\n";
  EXPECT_NE(r.output.find("name\ttype\tchannels\trate_hz\thost\tsource_id\n"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(row), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("1 stream(s) answered"), std::string::npos) << r.output;
}

TEST(LslCli, BadNetworkOptionsAreRefusedByName) {
  const test::CommandResult scope = test::run("lsl list --lsl-scope galaxy");
  EXPECT_NE(scope.exit_code, 0);
  EXPECT_NE(scope.output.find("--lsl-scope"), std::string::npos) << scope.output;
  const test::CommandResult address = test::run("lsl list --lsl-address 300.1.2.3");
  EXPECT_NE(address.exit_code, 0);
  EXPECT_NE(address.output.find("--lsl-address"), std::string::npos) << address.output;
}

TEST(LslCli, StreamReplaysASessionWhole) {
  const test::TempDir dir;
  test::SimSession sim;
  sim.path = dir.file("s.h5");
  sim.seconds = 1.5;
  (void)test::record_sim_session(sim);
  const std::int64_t frames = io::SessionReader(sim.path).frame_count();
  ASSERT_GT(frames, 100);

  const test::CommandResult bad_rate = test::run("stream --session " + sim.path + " --rate 0x");
  EXPECT_EQ(bad_rate.exit_code, 1);
  EXPECT_NE(bad_rate.output.find("--rate"), std::string::npos) << bad_rate.output;

  auto cli = std::async(std::launch::async, [&] {
    return test::run("stream --session " + sim.path + " --rate 4x --lsl-name cli --wait 20");
  });
  const lsl::Resolved found = lsl::resolve(lsl::query_for("name", "cli-distances"), lsl::NetworkOptions{}, 10.0, 1);
  ASSERT_EQ(found.streams.size(), 1u);
  lsl::Inlet inlet(found.streams[0]);
  EXPECT_EQ(inlet.info().channels.size(), static_cast<std::size_t>(inlet.info().channel_count));
  std::int64_t received = 0;
  try {
    while (inlet.pull(3.0)) ++received;
    ADD_FAILURE() << "the stream did not end with the replay";
  } catch (const Error& e) {  // the replay's end closes the stream
    EXPECT_NE(std::string(e.what()).find("closed the stream"), std::string::npos) << e.what();
  }
  EXPECT_EQ(received, frames);
  const test::CommandResult r = cli.get();
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("streamed " + std::to_string(frames) + " frames and 0 events (0 dropped)"),
            std::string::npos) << r.output;
}

}  // namespace
}  // namespace metrack

namespace metrack {
namespace {

TEST(LslCli, RecordServesTheDistancesItRecords) {
  const test::TempDir dir;
  const std::string out = dir.file("live.h5");
  const test::CommandResult refused = test::run("record --device sim --duration 1 --out " + out + " --lsl-scope link");
  EXPECT_NE(refused.exit_code, 0);
  EXPECT_NE(refused.output.find("--lsl-scope applies with --lsl"), std::string::npos) << refused.output;

  auto cli = std::async(std::launch::async, [&] {
    return test::run("record --device sim --duration 4 --no-raw --out " + out + " --lsl --lsl-name rec");
  });
  const lsl::Resolved found = lsl::resolve(lsl::query_for("name", "rec-distances"), lsl::NetworkOptions{}, 10.0, 1);
  ASSERT_EQ(found.streams.size(), 1u);
  lsl::Inlet inlet(found.streams[0]);
  std::vector<lsl::Sample> got;
  try {
    while (auto s = inlet.pull(3.0)) got.push_back(*s);
  } catch (const Error&) {
    // the recording's end closes the stream
  }
  const test::CommandResult r = cli.get();
  ASSERT_EQ(r.exit_code, 0) << r.output;
  ASSERT_GT(got.size(), 100u);  // the stream was joined within the first seconds
  const io::SessionData d = io::SessionReader(out).read_frame_results();
  // The samples are consecutive frames of the session, with the session's values:
  // find the frame of the first one, then compare each.
  auto same = [&](const lsl::Sample& s, std::size_t f) {
    for (std::size_t p = 0; p < s.values.size(); ++p) {
      const bool valid = d.reason[p][f] == 0;
      if (valid ? s.values[p] != static_cast<float>(d.distance_m[p][f]) : !std::isnan(s.values[p])) return false;
    }
    return true;
  };
  std::size_t first = 0;
  while (first < static_cast<std::size_t>(d.frame_count()) && !same(got[0], first)) ++first;
  ASSERT_LE(first + got.size(), static_cast<std::size_t>(d.frame_count())) << "no such run of frames in the session";
  // Stamps: t0 + time_s, t0 fixed once the first second has been seen (lsl_stream.h).
  const double t0 = *got.back().time_s - d.time_s[first + got.size() - 1];
  for (std::size_t k = 0; k < got.size(); ++k) {
    const std::size_t f = first + k;
    EXPECT_TRUE(same(got[k], f)) << "frame " << f;
    if (d.time_s[f] > 1.5) EXPECT_NEAR(*got[k].time_s - d.time_s[f], t0, 1e-9) << "frame " << f;
  }
  // t0 is the LSL time of the recording's first sample: before the first sample arrived here.
  EXPECT_LT(t0, *got[0].time_s);
}

}  // namespace
}  // namespace metrack

namespace metrack {
namespace {

// record --lsl-reference's options as a user gets them wrong: each refused with one
// message naming the option, the entry or the stream, before anything is recorded
// (the reference itself: tests/io/lsl/reference_liblsl_test.cpp).
TEST(LslCli, RecordRefusesABadReferenceStreamOrMapping) {
  const test::TempDir dir;
  const std::string out = dir.file("ref.h5");
  const std::string base = "record --device sim --duration 1 --no-raw --out " + out + " ";
  const std::pair<const char*, const char*> cases[] = {
      {"--lsl-reference mocap", "--lsl-reference needs --lsl-map"},
      {"--lsl-map RB1=A0", "--lsl-map applies with --lsl-reference"},
      {"--lsl-reference mocap --lsl-map RB1", "'RB1' is not BODY=NODE"},
      {"--lsl-reference mocap --lsl-map RB1=A0,RB2=A0", "node 'A0' is mapped twice"},
      {"--lsl-reference mocap --lsl-map RB1=A0,RB2=Q7", "the rig has no node 'Q7'"},
      {"--lsl-reference mocap --lsl-map RB1=A0,RB2=A1", "maps no sensor node"},
      {"--lsl-reference nothing-here --lsl-map RB1=A0,RB2=S0", "LSL stream 'nothing-here': not found"},
      {"--lsl-reference mocap --lsl-map RB1=A0,RB2=S0 --lsl-name x", "--lsl-name applies with --lsl"},
  };
  for (const auto& [options, message] : cases) {
    const test::CommandResult r = test::run(base + options);
    EXPECT_NE(r.exit_code, 0) << options;
    EXPECT_NE(r.output.find(message), std::string::npos) << options << ": " << r.output;
    EXPECT_FALSE(std::filesystem::exists(out)) << options;
  }
}

}  // namespace
}  // namespace metrack
