// The LSL 1.10 messages metrack writes and reads, without a network: stream-info XML,
// XPath queries, the text requests and answers, the binary samples and the test
// pattern (against liblsl's definitions, written out here by hand).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "core/error.h"
#include "io/lsl/protocol.h"
#include "io/lsl/sample_codec.h"
#include "io/lsl/stream_info.h"

namespace metrack::lsl {
namespace {

StreamInfo example() {
  StreamInfo s;
  s.name = "metrack-distances";
  s.type = "Distances";
  s.channel_count = 2;
  s.nominal_srate_hz = 93.75;
  s.source_id = "rig-abc";
  s.uid = "0f1e2d3c-4b5a-6978-8796-a5b4c3d2e1f0";
  s.created_at_s = 12345.678901234567;
  s.hostname = "lab";
  s.v4data_port = 16573;
  s.v4service_port = 16572;
  s.channels = {{"A0-S0", "metres", "Distance", {{"actuator", "A0"}, {"sensor", "S0"}}},
                {"A0-S1", "metres", "Distance", {}}};
  s.desc_fields = {{"rig_fingerprint", "f00d"}, {"estimator", "matched"}};
  return s;
}

TEST(LslStreamInfo, FullinfoRoundTripsEveryField) {
  const StreamInfo s = example();
  const StreamInfo r = parse_stream_info(to_xml(s, true), "test");
  EXPECT_EQ(r.name, s.name);
  EXPECT_EQ(r.type, s.type);
  EXPECT_EQ(r.channel_count, 2);
  EXPECT_EQ(r.nominal_srate_hz, 93.75);
  EXPECT_EQ(r.format, ChannelFormat::kFloat32);
  EXPECT_EQ(r.source_id, "rig-abc");
  EXPECT_EQ(r.version, 110);
  EXPECT_EQ(r.created_at_s, s.created_at_s);  // 17 digits: the double comes back exactly
  EXPECT_EQ(r.uid, s.uid);
  EXPECT_EQ(r.session_id, "default");
  EXPECT_EQ(r.v4data_port, 16573);
  EXPECT_EQ(r.v4service_port, 16572);
  ASSERT_EQ(r.channels.size(), 2u);
  EXPECT_EQ(r.channels[0].label, "A0-S0");
  EXPECT_EQ(r.channels[0].unit, "metres");
  ASSERT_EQ(r.channels[0].extra.size(), 2u);
  EXPECT_EQ(r.channels[0].extra[1].second, "S0");
  EXPECT_EQ(r.desc_fields, s.desc_fields);
}

TEST(LslStreamInfo, ShortinfoHasAnEmptyDesc) {
  const std::string xml = to_xml(example(), false);
  EXPECT_EQ(xml.find("A0-S0"), std::string::npos);
  EXPECT_NE(xml.find("<desc />"), std::string::npos);
  EXPECT_TRUE(parse_stream_info(xml, "t").channels.empty());
}

TEST(LslStreamInfo, OutOfBoundsAndMalformedInfosAreRefusedNamingTheField) {
  auto refused = [](const std::string& from, const std::string& to, const std::string& word) {
    std::string xml = to_xml(example(), false);
    const std::size_t at = xml.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    xml.replace(at, from.size(), to);
    try {
      (void)parse_stream_info(xml, "LSL reply from 127.0.0.1");
      ADD_FAILURE() << "accepted " << to;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("127.0.0.1"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(word), std::string::npos) << e.what();
    }
  };
  refused("<channel_count>2<", "<channel_count>1025<", "channel_count");
  refused("<channel_count>2<", "<channel_count>-1<", "channel_count");
  refused("<nominal_srate>93.75<", "<nominal_srate>100001<", "nominal_srate");
  refused("<nominal_srate>93.75<", "<nominal_srate>nan<", "nominal_srate");
  refused("<channel_format>float32<", "<channel_format>int16<", "int16");
  refused("<v4data_port>16573<", "<v4data_port>70000<", "v4data_port");
  refused("<uid>0f1e", "<uid><", "");
  refused("</info>", "", "not XML");
}

TEST(LslQuery, XPathPredicatesAsLiblslSendsThem) {
  const StreamInfo s = example();
  EXPECT_TRUE(matches_query(s, ""));
  EXPECT_TRUE(matches_query(s, "session_id='default' and name='metrack-distances'"));
  EXPECT_TRUE(matches_query(s, "session_id='default' and type='Distances'"));
  EXPECT_FALSE(matches_query(s, "session_id='default' and name='other'"));
  EXPECT_TRUE(matches_query(s, "channel_count>1 and starts-with(name,'metrack')"));
  EXPECT_TRUE(matches_query(s, "desc/channels/channel[1]/label='A0-S0'"));
  EXPECT_FALSE(matches_query(s, "name='unterminated"));
  EXPECT_FALSE(matches_query(s, std::string(kMaxQueryBytes + 1, 'a')));
  EXPECT_TRUE(matches_query(s, "desc/channels/channel[label=//channel[2]/label]/unit='metres'"));
  EXPECT_FALSE(matches_query(s, "count(//*[//*[//*[1]]])>0"));  // nested past kMaxQueryNesting
  EXPECT_FALSE(matches_query(s, "name=']]]]' or count(//*[//*[//*[1]]])>0"));  // quoted brackets do not count
  EXPECT_TRUE(matches_query(s, "name!='[[[[' and type='Distances'"));
}

TEST(LslProtocol, ShortinfoRequestRoundTripsAndBadPortsAreRefused) {
  const UdpRequest r = parse_udp_request(format_shortinfo_request({"name='x'", 16580, "123456"}));
  ASSERT_TRUE(r.shortinfo);
  EXPECT_EQ(r.shortinfo->query, "name='x'");
  EXPECT_EQ(r.shortinfo->return_port, 16580);
  EXPECT_EQ(r.shortinfo->query_id, "123456");
  EXPECT_THROW(parse_udp_request("LSL:shortinfo\r\nq\r\n70000 1\r\n"), Error);
  EXPECT_THROW(parse_udp_request("LSL:shortinfo\r\nq\r\n"), Error);
  const UdpRequest unknown = parse_udp_request("LSL:something\r\n");
  EXPECT_FALSE(unknown.shortinfo || unknown.timedata);
}

TEST(LslProtocol, TimedataExchangeKeepsEveryDigit) {
  const double t0 = 98765.432109876543;
  const UdpRequest r = parse_udp_request(format_timedata_request({7, t0}));
  ASSERT_TRUE(r.timedata);
  EXPECT_EQ(r.timedata->wave_id, 7);
  EXPECT_EQ(r.timedata->t0_s, t0);
  const TimedataReply reply = parse_timedata_reply(format_timedata_reply({7, t0, t0 + 1e-4, t0 + 2e-4}));
  EXPECT_EQ(reply.t1_s, t0 + 1e-4);
  EXPECT_EQ(reply.t2_s, t0 + 2e-4);
  EXPECT_THROW(parse_timedata_reply(" 7 1 2"), Error);
  EXPECT_THROW(parse_timedata_reply(" 7 1 2 inf"), Error);
}

TEST(LslProtocol, StreamfeedRequestAsLiblslWritesIt) {
  // The request liblsl's data_receiver sends (header names in its spelling, a comment).
  const std::string head =
      "LSL:streamfeed/110 abc-uid\r\nNative-Byte-Order: 1234\r\nEndian-Performance: 12345\r\n"
      "Has-IEEE754-Floats: 1\r\nSupports-Subnormals: 0\r\nValue-Size: 4\r\n"
      "Data-Protocol-Version: 110\r\nMax-Buffer-Length: 33750 ; samples\r\nMax-Chunk-Length: 0\r\n"
      "Hostname: h\r\nSource-Id: s\r\nSession-Id: default\r\n\r\n";
  ASSERT_EQ(head_end(head), head.size());
  const FeedRequest r = parse_feed_request(head);
  EXPECT_EQ(r.protocol_version, 110);
  EXPECT_EQ(r.uid, "abc-uid");
  EXPECT_FALSE(r.supports_subnormals);
  EXPECT_EQ(r.value_size, 4);
  EXPECT_EQ(r.max_buffer_length, 33750);
  EXPECT_EQ(parse_feed_request("LSL:streamfeed\r\n360 0\r\n").protocol_version, 100);
  EXPECT_THROW(parse_feed_request("LSL:streamfeed/abc\r\n\r\n"), Error);
  EXPECT_FALSE(head_end("LSL:streamfeed/110\r\nA: 1\r\n"));
  EXPECT_THROW(head_end(std::string(kMaxHeaderBytes, 'x')), Error);
}

TEST(LslProtocol, FeedResponseRoundTrips) {
  FeedResponse r;
  r.uid = "u-1";
  r.suppress_subnormals = true;
  const FeedResponse back = parse_feed_response(format_feed_response(r));
  EXPECT_EQ(back.status, 200);
  EXPECT_EQ(back.uid, "u-1");
  EXPECT_EQ(back.byte_order, 1234);
  EXPECT_TRUE(back.suppress_subnormals);
  EXPECT_EQ(back.data_protocol_version, 110);
  FeedResponse not_found;
  not_found.status = 404;
  EXPECT_EQ(parse_feed_response(format_feed_response(not_found)).status, 404);
  EXPECT_THROW(parse_feed_response("HTTP/1.1 200 OK\r\n\r\n"), Error);
}

TEST(LslSamples, TestPatternIsLiblsls) {
  // liblsl: float32 channel k = (k + offset) * (k even ? 1 : -1), stamped 123456.789;
  // strings "10", "-11", "12", ...
  StreamInfo s = example();
  s.channel_count = 3;
  const std::string bytes = test_pattern_samples(s);
  ASSERT_EQ(bytes.size(), 2 * (1 + 8 + 3 * 4u));
  EXPECT_EQ(bytes[0], 2);
  double t = 0;
  std::memcpy(&t, bytes.data() + 1, 8);
  EXPECT_EQ(t, 123456.789);
  float v[3];
  std::memcpy(v, bytes.data() + 9, sizeof v);
  EXPECT_EQ(v[0], 4.0f);
  EXPECT_EQ(v[1], -5.0f);
  EXPECT_EQ(v[2], 6.0f);
  std::memcpy(v, bytes.data() + 21 + 9, sizeof v);
  EXPECT_EQ(v[1], -3.0f);
  s.format = ChannelFormat::kString;
  const std::string strings = test_pattern_samples(s);
  EXPECT_EQ(strings.substr(9, 11), std::string("\x01\x02" "10" "\x01\x03" "-11" "\x01\x02" "12", 11));
}

TEST(LslSamples, DecoderReadsWhatTheEncoderWroteInAnyPieces) {
  std::string bytes;
  const float a[2] = {1.5f, std::numeric_limits<float>::quiet_NaN()};
  const float b[2] = {std::numeric_limits<float>::denorm_min(), -0.0f};
  append_float_sample(bytes, 10.25, a, 2);
  append_float_sample(bytes, std::nullopt, b, 2);
  SampleDecoder d(ChannelFormat::kFloat32, 2, "t");
  std::vector<Sample> got;
  for (char c : bytes) {  // one byte at a time
    d.feed(std::string_view(&c, 1));
    while (auto s = d.next()) got.push_back(*s);
  }
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(*got[0].time_s, 10.25);
  EXPECT_EQ(std::memcmp(got[0].values.data(), a, sizeof a), 0);
  EXPECT_FALSE(got[1].time_s);
  EXPECT_EQ(std::memcmp(got[1].values.data(), b, sizeof b), 0);

  std::string text;
  const std::vector<std::string> marker = {std::string(300, 'm')};  // a 4-byte length
  append_string_sample(text, 3.0, marker);
  SampleDecoder ds(ChannelFormat::kString, 1, "t");
  ds.feed(text);
  const auto s = ds.next();
  ASSERT_TRUE(s);
  EXPECT_EQ(s->strings, marker);
}

TEST(LslSamples, BrokenStreamsAreRefusedNamingTheStream) {
  SampleDecoder d(ChannelFormat::kFloat32, 1, "LSL stream 'x'");
  d.feed(std::string("\x03", 1));
  try {
    (void)d.next();
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("'x'"), std::string::npos);
  }
  SampleDecoder ds(ChannelFormat::kString, 1, "LSL stream 'y'");
  ds.feed(std::string("\x01\x08\xff\xff\xff\xff\xff\xff\xff\x7f", 10));  // 2^63 bytes
  EXPECT_THROW((void)ds.next(), Error);
  EXPECT_THROW(SampleDecoder(ChannelFormat::kFloat32, 1025, "z"), Error);
}

}  // namespace
}  // namespace metrack::lsl
