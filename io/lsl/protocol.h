#pragma once
// The text messages of LSL protocol 1.10 (docs/dev/decisions/0036-lsl-protocol-110.md):
// the UDP shortinfo query and time-sync exchange, and the TCP streamfeed handshake.
// Pure functions over bytes, so each parser of network input has a fuzz target
// (tests/fuzz/fuzz_lsl_*.cpp). Parsers throw metrack::Error whose text starts "LSL".
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "io/lsl/stream_info.h"

namespace metrack::lsl {

inline constexpr std::uint16_t kMulticastPort = 16571;  // liblsl's ports.MulticastPort
inline constexpr std::uint16_t kBasePort = 16572;       // ports.BasePort
inline constexpr int kPortRange = 32;                   // ports.PortRange
inline constexpr int kProtocolVersion = 110;
inline constexpr std::size_t kMaxHeaderBytes = 16384;  // a request or response head

// "LSL:shortinfo\r\n<query>\r\n<return port> <query id>\r\n" (UDP).
struct ShortinfoRequest {
  std::string query;
  std::uint16_t return_port = 0;
  std::string query_id;
};
std::string format_shortinfo_request(const ShortinfoRequest& request);

// What a UDP datagram to a stream's service port asks for.
struct TimedataRequest {
  int wave_id = 0;
  double t0_s = 0.0;  // the asker's clock at sending
};
struct UdpRequest {
  std::optional<ShortinfoRequest> shortinfo;
  std::optional<TimedataRequest> timedata;
};
// Parses a datagram; an unknown method gives neither (liblsl ignores those). Throws
// on a known method with malformed fields.
UdpRequest parse_udp_request(std::string_view datagram);

// The reply to a shortinfo query: "<query id>\r\n<shortinfo xml>".
std::string format_shortinfo_reply(const std::string& query_id, const std::string& shortinfo_xml);
struct ShortinfoReply {
  std::string query_id;
  std::string xml;
};
ShortinfoReply split_shortinfo_reply(std::string_view datagram);

// "LSL:timedata\r\n<wave id> <t0>\r\n" and its reply " <wave id> <t0> <t1> <t2>":
// t1 when the server received the request, t2 when it sent the reply (its clock).
std::string format_timedata_request(const TimedataRequest& request);
struct TimedataReply {
  int wave_id = 0;
  double t0_s = 0.0, t1_s = 0.0, t2_s = 0.0;
};
std::string format_timedata_reply(const TimedataReply& reply);
TimedataReply parse_timedata_reply(std::string_view datagram);

// The streamfeed request a client sends on the data port:
// "LSL:streamfeed/110 <uid>\r\n" then "Key: value\r\n" lines and an empty line.
struct FeedRequest {
  int protocol_version = 0;  // 100 for the old "LSL:streamfeed" without version
  std::string uid;           // empty: any
  int native_byte_order = 1234;
  bool has_ieee754_floats = true;
  bool supports_subnormals = true;
  // -1: not sent. A string stream sends none: liblsl's is sizeof(std::string) of
  // its own build, which an outlet of another build compares with its own and, on a
  // difference, falls back to protocol 1.00 (liblsl 1.12 does).
  int value_size = -1;
  int max_buffer_length = 0;  // samples the client buffers (0: info only, no samples)
  int max_chunk_length = 0;
};
std::string format_feed_request(const FeedRequest& request, const StreamInfo& info);

// The first line of a TCP request: "LSL:shortinfo", "LSL:fullinfo", "LSL:streamfeed/110 uid".
enum class TcpMethod { kShortinfo, kFullinfo, kStreamfeed, kUnknown };
TcpMethod tcp_method(std::string_view first_line);

// Parses a whole streamfeed request head (up to and including the empty line).
// Throws on a malformed version or header value.
FeedRequest parse_feed_request(std::string_view head);

// The server's answer: "LSL/110 200 OK\r\n" and its headers, or an error status.
struct FeedResponse {
  int status = 200;
  int protocol_version = kProtocolVersion;
  std::string uid;
  int byte_order = 1234;
  bool suppress_subnormals = false;
  int data_protocol_version = kProtocolVersion;
};
std::string format_feed_response(const FeedResponse& response);
FeedResponse parse_feed_response(std::string_view head);

// Where the head of a request or response ends (the index after "\r\n\r\n"), or
// nullopt when not yet complete. Throws when no end is within kMaxHeaderBytes.
std::optional<std::size_t> head_end(std::string_view bytes);

}  // namespace metrack::lsl
