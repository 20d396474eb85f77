// metrack's resolver and inlet reading outlets of the real liblsl (1.12, protocol 110),
// and a stream that breaks its own info, in a private network namespace
// (tests/support/in_private_netns.sh).
#include <gtest/gtest.h>

#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <thread>

#include "core/error.h"
#include "io/lsl/clock.h"
#include "io/lsl/inlet.h"
#include "io/lsl/protocol.h"
#include "io/lsl/resolver.h"
#include "io/lsl/sample_codec.h"
#include "tests/io/lsl/liblsl_api.h"

namespace metrack::lsl {
namespace {

using test::LibLsl;

struct LiblslOutlet {
  test::lsl_streaminfo info = nullptr;
  test::lsl_outlet outlet = nullptr;
  LiblslOutlet(const char* name, const char* type, int channels, double rate, int format) {
    const LibLsl& lsl = LibLsl::get();
    info = lsl.create_streaminfo(name, type, channels, rate, format, "liblsl-test-source");
    outlet = lsl.create_outlet(info, 0, 360);
  }
  ~LiblslOutlet() {
    LibLsl::get().destroy_outlet(outlet);
    LibLsl::get().destroy_streaminfo(info);
  }
};

StreamInfo resolve_one(const std::string& prop, const std::string& value) {
  const Resolved r = resolve(query_for(prop, value), NetworkOptions{}, 5.0, 1);
  EXPECT_EQ(r.streams.size(), 1u) << prop << "=" << value;
  for (const std::string& n : r.notes) ADD_FAILURE() << n;
  return r.streams.empty() ? StreamInfo{} : r.streams[0];
}

TEST(LslInletWithLiblsl, ResolvesAndReadsALiblslOutletBitExact) {
  const LibLsl& lsl = LibLsl::get();
  LiblslOutlet out("liblsl-eeg", "EEG", 5, 500.0, test::cft_float32);
  const StreamInfo found = resolve_one("name", "liblsl-eeg");
  ASSERT_FALSE(found.uid.empty());
  EXPECT_EQ(found.type, "EEG");
  EXPECT_EQ(found.channel_count, 5);
  EXPECT_EQ(found.nominal_srate_hz, 500.0);
  EXPECT_EQ(found.source_id, "liblsl-test-source");
  EXPECT_EQ(found.v4address, "127.0.0.1");
  EXPECT_EQ(resolve_one("type", "EEG").uid, found.uid);
  EXPECT_TRUE(resolve(query_for("name", "nothing-here"), NetworkOptions{}, 0.6).streams.empty());

  Inlet inlet(found);
  ASSERT_EQ(lsl.wait_for_consumers(out.outlet, 5.0), 1);
  constexpr int kSamples = 250;
  const double t0 = lsl.local_clock();
  auto value = [](int n, int c) { return static_cast<float>(std::sin(0.01 * n + c) * 1e-3); };
  for (int n = 0; n < kSamples; ++n) {
    float v[5];
    for (int c = 0; c < 5; ++c) v[c] = value(n, c);
    lsl.push_sample_ftp(out.outlet, v, t0 + n / 500.0, 1);
  }
  const double correction = inlet.time_correction();
  EXPECT_LT(std::abs(correction), 1e-3);
  for (int n = 0; n < kSamples; ++n) {
    const std::optional<Sample> s = inlet.pull(5.0);
    ASSERT_TRUE(s) << "sample " << n;
    ASSERT_EQ(s->values.size(), 5u);
    for (int c = 0; c < 5; ++c) {
      const float want = value(n, c);
      EXPECT_EQ(std::memcmp(&s->values[c], &want, sizeof want), 0) << "sample " << n << " channel " << c;
    }
    EXPECT_NEAR(*s->time_s + correction, t0 + n / 500.0, 1e-3);
  }
}

TEST(LslInletWithLiblsl, ReadsALiblslMarkerStream) {
  const LibLsl& lsl = LibLsl::get();
  LiblslOutlet out("liblsl-markers", "Markers", 1, 0.0, test::cft_string);
  Inlet inlet(resolve_one("name", "liblsl-markers"));
  EXPECT_EQ(inlet.info().format, ChannelFormat::kString);
  ASSERT_EQ(lsl.wait_for_consumers(out.outlet, 5.0), 1);
  const std::vector<std::string> sent = {"go", std::string(400, 'y'), ""};
  const double t0 = lsl.local_clock();
  for (std::size_t k = 0; k < sent.size(); ++k) {
    const char* p = sent[k].c_str();
    lsl.push_sample_strtp(out.outlet, &p, t0 + k, 1);
  }
  for (std::size_t k = 0; k < sent.size(); ++k) {
    const std::optional<Sample> s = inlet.pull(5.0);
    ASSERT_TRUE(s);
    ASSERT_EQ(s->strings.size(), 1u);
    EXPECT_EQ(s->strings[0], sent[k]);
    EXPECT_EQ(*s->time_s, t0 + k);
  }
}

// A fake outlet on a data port: answers fullinfo with `info` and the streamfeed with
// `feed` (head and samples as given), then closes.
class FakeOutlet {
 public:
  FakeOutlet(StreamInfo info, std::string feed) : listener_(tcp_listener("127.0.0.1")) {
    info.v4address = "127.0.0.1";
    info.v4data_port = local_port(listener_.get());
    info_ = info;
    thread_ = std::thread([this, feed = std::move(feed)] {
      for (int k = 0; k < 2; ++k) {
        pollfd p{listener_.get(), POLLIN, 0};
        if (poll(&p, 1, 5000) != 1) return;
        const Fd c(accept(listener_.get(), nullptr, nullptr));
        std::string in;
        char buf[4096];
        while (in.find("\r\n") == std::string::npos) {
          const ssize_t n = recv(c.get(), buf, sizeof buf, 0);
          if (n <= 0) break;
          in.append(buf, static_cast<std::size_t>(n));
        }
        const std::string reply = in.rfind("LSL:fullinfo", 0) == 0 ? to_xml(info_, true) : feed;
        (void)send(c.get(), reply.data(), reply.size(), MSG_NOSIGNAL);
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
      }
    });
  }
  ~FakeOutlet() { thread_.join(); }
  const StreamInfo& info() const { return info_; }

 private:
  Fd listener_;
  StreamInfo info_;
  std::thread thread_;
};

StreamInfo fake_info() {
  StreamInfo s;
  s.name = "broken";
  s.type = "EEG";
  s.channel_count = 2;
  s.nominal_srate_hz = 100.0;
  s.uid = "fake-uid";
  return s;
}

std::string ok_head(const std::string& uid) {
  FeedResponse r;
  r.uid = uid;
  return format_feed_response(r);
}

void expect_dropped(const StreamInfo& info, const std::string& why) {
  try {
    Inlet inlet(info, InletOptions{360.0, 2.0});
    (void)inlet.pull(1.0);
    (void)inlet.pull(1.0);
    ADD_FAILURE() << "the stream was taken in: " << why;
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("'broken'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(why), std::string::npos) << e.what();
  }
}

TEST(LslInlet, AStreamThatBreaksItsInfoIsDroppedWithAMessage) {
  const StreamInfo info = fake_info();
  {  // a test pattern with a sign wrong
    std::string pattern;
    const float wrong[2] = {4.0f, 5.0f};
    append_float_sample(pattern, kTestPatternTime_s, wrong, 2);
    append_float_sample(pattern, kTestPatternTime_s, wrong, 2);
    FakeOutlet fake(info, ok_head("fake-uid") + pattern);
    expect_dropped(fake.info(), "test-pattern");
  }
  {  // a test pattern of 3 channels where the info says 2: the stream is out of step
    StreamInfo three = info;
    three.channel_count = 3;
    FakeOutlet fake(info, ok_head("fake-uid") + test_pattern_samples(three));
    expect_dropped(fake.info(), "tag");
  }
  {  // another stream's uid in the answer
    FakeOutlet fake(info, ok_head("other-uid") + test_pattern_samples(info));
    expect_dropped(fake.info(), "uid");
  }
  {  // a sample with tag 7 after a good handshake
    FakeOutlet fake(info, ok_head("fake-uid") + test_pattern_samples(info) + std::string("\x07", 1));
    expect_dropped(fake.info(), "tag");
  }
}

}  // namespace
}  // namespace metrack::lsl
