// metrack's outlet read by the real liblsl (1.12, protocol 110) in a private network
// namespace (tests/support/in_private_netns.sh; LSLAPICFG keeps liblsl on the machine).
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <thread>

#include <sys/socket.h>

#include <pugixml.hpp>

#include "io/lsl/clock.h"
#include "io/lsl/outlet.h"
#include "io/lsl/protocol.h"
#include "tests/io/lsl/liblsl_api.h"

namespace metrack::lsl {
namespace {

using test::LibLsl;

StreamInfo distances_info(const std::string& name, int channels, double rate_hz) {
  StreamInfo s;
  s.name = name;
  s.type = "Distances";
  s.channel_count = channels;
  s.nominal_srate_hz = rate_hz;
  s.source_id = "metrack-test-rig";
  for (int k = 0; k < channels; ++k)
    s.channels.push_back({"A0-S" + std::to_string(k), "metres", "Distance", {{"sensor", "S" + std::to_string(k)}}});
  s.desc_fields = {{"estimator", "matched"}};
  return s;
}

// Resolves exactly one stream by a property; the handle is liblsl's.
test::lsl_streaminfo resolve_one(const char* prop, const std::string& value) {
  const LibLsl& lsl = LibLsl::get();
  test::lsl_streaminfo found[4] = {};
  const int n = lsl.resolve_byprop(found, 4, prop, value.c_str(), 1, 5.0);
  EXPECT_EQ(n, 1) << "liblsl resolved " << n << " streams with " << prop << "=" << value;
  for (int k = 1; k < n; ++k) lsl.destroy_streaminfo(found[k]);
  return n >= 1 ? found[0] : nullptr;
}

TEST(LslOutletWithLiblsl, LiblslSpeaksProtocol110) { EXPECT_EQ(LibLsl::get().protocol_version(), 110); }

TEST(LslOutletWithLiblsl, ResolvedByNameAndTypeWithItsInfo) {
  const LibLsl& lsl = LibLsl::get();
  Server server({distances_info("metrack-resolve", 3, 93.75)}, NetworkOptions{});
  test::lsl_streaminfo by_name = resolve_one("name", "metrack-resolve");
  ASSERT_NE(by_name, nullptr);
  EXPECT_STREQ(lsl.get_type(by_name), "Distances");
  EXPECT_EQ(lsl.get_channel_count(by_name), 3);
  EXPECT_EQ(lsl.get_nominal_srate(by_name), 93.75);
  EXPECT_STREQ(lsl.get_source_id(by_name), "metrack-test-rig");
  EXPECT_EQ(std::string(lsl.get_hostname(by_name)), server.outlet(0).info().hostname);
  lsl.destroy_streaminfo(by_name);
  test::lsl_streaminfo by_type = resolve_one("type", "Distances");
  ASSERT_NE(by_type, nullptr);
  EXPECT_STREQ(lsl.get_name(by_type), "metrack-resolve");
  lsl.destroy_streaminfo(by_type);
  test::lsl_streaminfo none[2] = {};
  EXPECT_EQ(lsl.resolve_byprop(none, 2, "name", "no-such-stream", 1, 1.0), 0);
}

TEST(LslOutletWithLiblsl, FullInfoCarriesChannelLabelsAndUnits) {
  const LibLsl& lsl = LibLsl::get();
  Server server({distances_info("metrack-fullinfo", 4, 93.75)}, NetworkOptions{});
  test::lsl_streaminfo info = resolve_one("name", "metrack-fullinfo");
  ASSERT_NE(info, nullptr);
  test::lsl_inlet inlet = lsl.create_inlet(info, 360, 0, 1);
  int32_t ec = 0;
  test::lsl_streaminfo full = lsl.get_fullinfo(inlet, 5.0, &ec);
  ASSERT_EQ(ec, 0);
  char* xml = lsl.get_xml(full);
  pugi::xml_document doc;
  ASSERT_TRUE(doc.load_string(xml));
  lsl.destroy_string(xml);
  int k = 0;
  for (pugi::xml_node ch : doc.child("info").child("desc").child("channels").children("channel")) {
    EXPECT_EQ(std::string(ch.child_value("label")), "A0-S" + std::to_string(k));
    EXPECT_STREQ(ch.child_value("unit"), "metres");
    EXPECT_EQ(std::string(ch.child_value("sensor")), "S" + std::to_string(k));
    ++k;
  }
  EXPECT_EQ(k, 4);
  EXPECT_STREQ(doc.child("info").child("desc").child_value("estimator"), "matched");
  lsl.destroy_streaminfo(full);
  lsl.destroy_inlet(inlet);
  lsl.destroy_streaminfo(info);
}

TEST(LslOutletWithLiblsl, SamplesArriveBitExactWithTheirTimeStamps) {
  const LibLsl& lsl = LibLsl::get();
  Server server({distances_info("metrack-samples", 3, 93.75)}, NetworkOptions{});
  test::lsl_streaminfo info = resolve_one("name", "metrack-samples");
  ASSERT_NE(info, nullptr);
  test::lsl_inlet inlet = lsl.create_inlet(info, 360, 0, 1);
  int32_t ec = 0;
  lsl.open_stream(inlet, 5.0, &ec);
  ASSERT_EQ(ec, 0);
  for (int wait = 0; wait < 500 && server.outlet(0).consumers() == 0; ++wait)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_EQ(server.outlet(0).consumers(), 1);

  constexpr int kSamples = 300;
  const double t0 = local_clock_s();
  auto value = [](int n, int c) -> float {
    if (n == 7 && c == 1) return std::numeric_limits<float>::quiet_NaN();  // an invalid pair
    if (n == 8 && c == 2) return std::numeric_limits<float>::denorm_min();
    return static_cast<float>(0.1 * n + 0.01 * c + 1.0 / 3.0);
  };
  for (int n = 0; n < kSamples; ++n) {
    const float v[3] = {value(n, 0), value(n, 1), value(n, 2)};
    ASSERT_TRUE(server.outlet(0).push(v, t0 + n / 93.75));
    // Faster than real time, but within the hand-over queue (2 s of samples).
    if (n % 32 == 31) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  const double correction = lsl.time_correction(inlet, 5.0, &ec);
  ASSERT_EQ(ec, 0);
  EXPECT_LT(std::abs(correction), 1e-3);  // one machine, one clock
  for (int n = 0; n < kSamples; ++n) {
    float got[3] = {};
    const double stamp = lsl.pull_sample_f(inlet, got, 3, 5.0, &ec);
    ASSERT_EQ(ec, 0);
    ASSERT_NE(stamp, 0.0) << "sample " << n << " did not arrive";
    const float want[3] = {value(n, 0), value(n, 1), value(n, 2)};
    EXPECT_EQ(std::memcmp(got, want, sizeof want), 0) << "sample " << n;
    EXPECT_NEAR(stamp + correction, t0 + n / 93.75, 1e-3) << "sample " << n;
  }
  EXPECT_EQ(server.outlet(0).dropped(), 0u);
  lsl.destroy_inlet(inlet);
  lsl.destroy_streaminfo(info);
}

TEST(LslOutletWithLiblsl, StringMarkersArriveWithTheirTimeStamps) {
  const LibLsl& lsl = LibLsl::get();
  StreamInfo markers;
  markers.name = "metrack-markers";
  markers.type = "Markers";
  markers.channel_count = 1;
  markers.format = ChannelFormat::kString;
  markers.source_id = "metrack-test-rig-events";
  Server server({markers}, NetworkOptions{});
  test::lsl_streaminfo info = resolve_one("type", "Markers");
  ASSERT_NE(info, nullptr);
  test::lsl_inlet inlet = lsl.create_inlet(info, 360, 0, 1);
  int32_t ec = 0;
  lsl.open_stream(inlet, 5.0, &ec);
  ASSERT_EQ(ec, 0);
  for (int wait = 0; wait < 500 && server.outlet(0).consumers() == 0; ++wait)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  const std::vector<std::string> sent = {"recording started", "", std::string(700, 'x') + "|long", "alarm: S3"};
  const double t0 = local_clock_s();
  for (std::size_t k = 0; k < sent.size(); ++k) ASSERT_TRUE(server.outlet(0).push({sent[k]}, t0 + 0.25 * k));
  for (std::size_t k = 0; k < sent.size(); ++k) {
    char* got = nullptr;
    const double stamp = lsl.pull_sample_str(inlet, &got, 1, 5.0, &ec);
    ASSERT_EQ(ec, 0);
    ASSERT_NE(got, nullptr);
    EXPECT_EQ(std::string(got), sent[k]);
    EXPECT_NEAR(stamp, t0 + 0.25 * k, 1e-9);
    lsl.destroy_string(got);
  }
  lsl.destroy_inlet(inlet);
  lsl.destroy_streaminfo(info);
}

// A consumer that stops reading: the producer's pushes keep being taken (none
// dropped at the hand-over), the backlog for that consumer stays bounded (oldest
// dropped), and when it reads again it gets the newest samples, in order.
TEST(LslOutletWithLiblsl, AStalledConsumerNeverSlowsTheProducer) {
  const LibLsl& lsl = LibLsl::get();
  ServerOptions options;
  options.max_buffered_s = 1.0;  // 1000 samples per consumer at 1 kHz
  Server server({distances_info("metrack-stall", 4, 1000.0)}, NetworkOptions{}, options);
  test::lsl_streaminfo info = resolve_one("name", "metrack-stall");
  ASSERT_NE(info, nullptr);
  test::lsl_inlet inlet = lsl.create_inlet(info, 1, 0, 1);  // liblsl keeps 1 s = 1000 samples
  int32_t ec = 0;
  lsl.open_stream(inlet, 5.0, &ec);
  for (int wait = 0; wait < 500 && server.outlet(0).consumers() == 0; ++wait)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_EQ(server.outlet(0).consumers(), 1);
  // A second consumer that asks for everything and never reads a byte.
  const StreamInfo& served = server.outlet(0).info();
  const Fd stalled = tcp_connect("127.0.0.1", served.v4data_port, 5.0);
  FeedRequest request;
  request.protocol_version = 110;
  request.uid = served.uid;
  request.value_size = 4;
  request.max_buffer_length = 100000000;
  const std::string head = format_feed_request(request, served);
  ASSERT_EQ(send(stalled.get(), head.data(), head.size(), MSG_NOSIGNAL), static_cast<ssize_t>(head.size()));
  for (int wait = 0; wait < 500 && server.outlet(0).consumers() < 2; ++wait)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_EQ(server.outlet(0).consumers(), 2);
  constexpr int kPushed = 40000;  // 40 s of samples while nobody pulls
  const double t0 = local_clock_s();
  for (int n = 0; n < kPushed; ++n) {
    const float v[4] = {static_cast<float>(n), 1.0f, 2.0f, 3.0f};
    ASSERT_TRUE(server.outlet(0).push(v, t0 + n * 1e-3)) << "hand-over full at sample " << n;
    if (n % 100 == 99) std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_EQ(server.outlet(0).dropped(), 0u);
  int received = 0;
  float last = -1.0f;
  for (;;) {
    float got[4] = {};
    const double stamp = lsl.pull_sample_f(inlet, got, 4, 0.5, &ec);
    if (stamp == 0.0) break;
    EXPECT_GT(got[0], last);  // in order; what was dropped is the oldest
    last = got[0];
    ++received;
  }
  EXPECT_EQ(last, static_cast<float>(kPushed - 1));  // the newest arrived
  // At most liblsl's buffer, metrack's backlog and what the two sockets hold.
  EXPECT_LT(received, kPushed / 2);
  EXPECT_GT(received, 0);
  lsl.destroy_inlet(inlet);
  lsl.destroy_streaminfo(info);
}

}  // namespace
}  // namespace metrack::lsl
