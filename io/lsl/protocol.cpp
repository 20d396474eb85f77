#include "io/lsl/protocol.h"

#include <cctype>
#include <charconv>
#include <cmath>
#include <locale>
#include <sstream>
#include <vector>

#include "core/error.h"

namespace metrack::lsl {
namespace {

[[noreturn]] void fail(const std::string& what) { throw Error("LSL: " + what); }

std::string_view trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

// Splits at '\n' (a '\r' before it is trimmed away with the other blanks).
std::vector<std::string_view> lines_of(std::string_view text) {
  std::vector<std::string_view> lines;
  while (!text.empty()) {
    const std::size_t nl = text.find('\n');
    lines.push_back(text.substr(0, nl));
    if (nl == std::string_view::npos) break;
    text.remove_prefix(nl + 1);
  }
  return lines;
}

std::string shown(std::string_view s) {
  std::string out;
  for (char c : s.substr(0, 40)) out += std::isprint(static_cast<unsigned char>(c)) ? c : '?';
  return out;
}

long whole(std::string_view text, long lo, long hi, const char* what) {
  text = trim(text);
  long v = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || end != text.data() + text.size() || v < lo || v > hi)
    fail(std::string(what) + " is '" + shown(text) + "', not a whole number in [" +
         std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return v;
}

double real(std::string_view text, const char* what) {
  text = trim(text);
  std::istringstream is{std::string(text)};
  is.imbue(std::locale::classic());
  double v = NAN;
  is >> v;
  if (text.empty() || is.fail() || !is.eof() || !std::isfinite(v))
    fail(std::string(what) + " is '" + shown(text) + "', not a finite number");
  return v;
}

std::string number_text(double v) {
  std::ostringstream os;
  os.imbue(std::locale::classic());
  os.precision(17);
  os << v;
  return os.str();
}

// Whitespace-separated words of one line.
std::vector<std::string_view> words(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && std::isspace(static_cast<unsigned char>(line[i]))) ++i;
    const std::size_t start = i;
    while (i < line.size() && !std::isspace(static_cast<unsigned char>(line[i]))) ++i;
    if (i > start) out.push_back(line.substr(start, i - start));
  }
  return out;
}

// liblsl's header lines: "Key: value" with any ";comment" cut and the key lower-cased.
template <typename F>
void for_each_header(const std::vector<std::string_view>& lines, std::size_t first, F&& f) {
  for (std::size_t k = first; k < lines.size(); ++k) {
    std::string_view line = trim(lines[k]);
    if (line.empty()) break;
    const std::size_t colon = line.find(':');
    if (colon == std::string_view::npos) continue;  // liblsl skips such lines too
    std::string_view rest = line.substr(colon + 1);
    if (const std::size_t semi = rest.find(';'); semi != std::string_view::npos) rest = rest.substr(0, semi);
    std::string key(trim(line.substr(0, colon)));
    for (char& c : key) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    f(key, trim(rest));
  }
}

bool flag(std::string_view v, const char* what) { return whole(v, 0, 1, what) != 0; }

}  // namespace

std::string format_shortinfo_request(const ShortinfoRequest& r) {
  return "LSL:shortinfo\r\n" + r.query + "\r\n" + std::to_string(r.return_port) + " " + r.query_id + "\r\n";
}

UdpRequest parse_udp_request(std::string_view datagram) {
  const std::vector<std::string_view> lines = lines_of(datagram);
  UdpRequest out;
  if (lines.empty()) return out;
  const std::string_view method = trim(lines[0]);
  if (method == "LSL:shortinfo") {
    if (lines.size() < 3) fail("shortinfo request without query and return-port lines");
    ShortinfoRequest r;
    r.query = std::string(trim(lines[1]));
    if (r.query.size() > kMaxQueryBytes)
      fail("shortinfo query of " + std::to_string(r.query.size()) + " bytes (at most " +
           std::to_string(kMaxQueryBytes) + ")");
    const std::vector<std::string_view> w = words(lines[2]);
    if (w.size() < 2) fail("shortinfo request's last line is '" + shown(lines[2]) + "', not '<port> <id>'");
    r.return_port = static_cast<std::uint16_t>(whole(w[0], 1, 65535, "shortinfo return port"));
    r.query_id = std::string(w[1].substr(0, 64));
    out.shortinfo = std::move(r);
  } else if (method == "LSL:timedata") {
    if (lines.size() < 2) fail("timedata request without wave id and time");
    const std::vector<std::string_view> w = words(lines[1]);
    if (w.size() < 2) fail("timedata request is '" + shown(lines[1]) + "', not '<wave id> <t0>'");
    TimedataRequest t;
    t.wave_id = static_cast<int>(whole(w[0], -2147483647L - 1, 2147483647L, "timedata wave id"));
    t.t0_s = real(w[1], "timedata t0");
    out.timedata = t;
  }
  return out;
}

std::string format_shortinfo_reply(const std::string& query_id, const std::string& shortinfo_xml) {
  return query_id + "\r\n" + shortinfo_xml;
}

ShortinfoReply split_shortinfo_reply(std::string_view datagram) {
  const std::size_t nl = datagram.find('\n');
  if (nl == std::string_view::npos) fail("shortinfo reply without a query-id line");
  return {std::string(trim(datagram.substr(0, nl))), std::string(datagram.substr(nl + 1))};
}

std::string format_timedata_request(const TimedataRequest& r) {
  return "LSL:timedata\r\n" + std::to_string(r.wave_id) + " " + number_text(r.t0_s) + "\r\n";
}

std::string format_timedata_reply(const TimedataReply& r) {
  return " " + std::to_string(r.wave_id) + " " + number_text(r.t0_s) + " " + number_text(r.t1_s) + " " +
         number_text(r.t2_s);
}

TimedataReply parse_timedata_reply(std::string_view datagram) {
  const std::vector<std::string_view> w = words(datagram);
  if (w.size() != 4) fail("timedata reply '" + shown(datagram) + "' has not 4 fields");
  TimedataReply r;
  r.wave_id = static_cast<int>(whole(w[0], -2147483647L - 1, 2147483647L, "timedata reply wave id"));
  r.t0_s = real(w[1], "timedata reply t0");
  r.t1_s = real(w[2], "timedata reply t1");
  r.t2_s = real(w[3], "timedata reply t2");
  return r;
}

std::string format_feed_request(const FeedRequest& r, const StreamInfo& info) {
  std::string s = "LSL:streamfeed/" + std::to_string(r.protocol_version) + " " + r.uid + "\r\n";
  s += "Native-Byte-Order: " + std::to_string(r.native_byte_order) + "\r\n";
  s += "Endian-Performance: 0\r\n";
  s += std::string("Has-IEEE754-Floats: ") + (r.has_ieee754_floats ? "1" : "0") + "\r\n";
  s += std::string("Supports-Subnormals: ") + (r.supports_subnormals ? "1" : "0") + "\r\n";
  if (r.value_size >= 0) s += "Value-Size: " + std::to_string(r.value_size) + "\r\n";
  s += "Data-Protocol-Version: " + std::to_string(r.protocol_version) + "\r\n";
  s += "Max-Buffer-Length: " + std::to_string(r.max_buffer_length) + "\r\n";
  s += "Max-Chunk-Length: " + std::to_string(r.max_chunk_length) + "\r\n";
  s += "Hostname: " + info.hostname + "\r\n";
  s += "Source-Id: " + info.source_id + "\r\n";
  s += "Session-Id: " + info.session_id + "\r\n\r\n";
  return s;
}

TcpMethod tcp_method(std::string_view first_line) {
  const std::string_view m = trim(first_line);
  if (m == "LSL:shortinfo") return TcpMethod::kShortinfo;
  if (m == "LSL:fullinfo") return TcpMethod::kFullinfo;
  if (m == "LSL:streamfeed" || m.substr(0, 15) == "LSL:streamfeed/") return TcpMethod::kStreamfeed;
  return TcpMethod::kUnknown;
}

FeedRequest parse_feed_request(std::string_view head) {
  const std::vector<std::string_view> lines = lines_of(head);
  if (lines.empty() || tcp_method(lines[0]) != TcpMethod::kStreamfeed)
    fail("streamfeed request starts '" + shown(lines.empty() ? "" : lines[0]) + "'");
  const std::vector<std::string_view> w = words(lines[0]);
  FeedRequest r;
  if (w[0] == "LSL:streamfeed") {
    r.protocol_version = 100;
    return r;
  }
  r.protocol_version = static_cast<int>(whole(w[0].substr(15), 100, 100000, "streamfeed protocol version"));
  if (w.size() > 1) r.uid = std::string(w[1].substr(0, 128));
  for_each_header(lines, 1, [&](const std::string& key, std::string_view v) {
    if (key == "native-byte-order") r.native_byte_order = static_cast<int>(whole(v, 0, 99999, "Native-Byte-Order"));
    else if (key == "has-ieee754-floats") r.has_ieee754_floats = flag(v, "Has-IEEE754-Floats");
    else if (key == "supports-subnormals") r.supports_subnormals = flag(v, "Supports-Subnormals");
    else if (key == "value-size") r.value_size = static_cast<int>(whole(v, 0, 64, "Value-Size"));
    else if (key == "max-buffer-length")
      r.max_buffer_length = static_cast<int>(whole(v, -2147483647L - 1, 2147483647L, "Max-Buffer-Length"));
    else if (key == "max-chunk-length")
      r.max_chunk_length = static_cast<int>(whole(v, -2147483647L - 1, 2147483647L, "Max-Chunk-Length"));
    else if (key == "protocol-version" || key == "data-protocol-version")
      r.protocol_version = static_cast<int>(whole(v, 100, 100000, "Data-Protocol-Version"));
  });
  return r;
}

std::string format_feed_response(const FeedResponse& r) {
  const std::string version = "LSL/" + std::to_string(r.protocol_version);
  if (r.status == 404) return version + " 404 Not found\r\n";
  if (r.status == 505) return version + " 505 Version not supported\r\n";
  std::string s = version + " 200 OK\r\n";
  s += "UID: " + r.uid + "\r\n";
  s += "Byte-Order: " + std::to_string(r.byte_order) + "\r\n";
  s += std::string("Suppress-Subnormals: ") + (r.suppress_subnormals ? "1" : "0") + "\r\n";
  s += "Data-Protocol-Version: " + std::to_string(r.data_protocol_version) + "\r\n\r\n";
  return s;
}

FeedResponse parse_feed_response(std::string_view head) {
  const std::vector<std::string_view> lines = lines_of(head);
  const std::vector<std::string_view> w = words(lines.empty() ? std::string_view() : lines[0]);
  if (w.size() < 3 || w[0].substr(0, 4) != "LSL/")
    fail("streamfeed response starts '" + shown(lines.empty() ? "" : lines[0]) + "', not 'LSL/<version> <status> ...'");
  FeedResponse r;
  r.protocol_version = static_cast<int>(whole(w[0].substr(4), 100, 100000, "response protocol version"));
  r.status = static_cast<int>(whole(w[1], 100, 999, "response status"));
  r.data_protocol_version = 0;
  for_each_header(lines, 1, [&](const std::string& key, std::string_view v) {
    if (key == "uid") r.uid = std::string(v.substr(0, 128));
    else if (key == "byte-order") r.byte_order = static_cast<int>(whole(v, 0, 99999, "Byte-Order"));
    else if (key == "suppress-subnormals") r.suppress_subnormals = flag(v, "Suppress-Subnormals");
    else if (key == "data-protocol-version")
      r.data_protocol_version = static_cast<int>(whole(v, 100, 100000, "Data-Protocol-Version"));
  });
  return r;
}

std::optional<std::size_t> head_end(std::string_view bytes) {
  const std::size_t at = bytes.find("\r\n\r\n");
  if (at != std::string_view::npos && at + 4 <= kMaxHeaderBytes) return at + 4;
  if (bytes.size() >= kMaxHeaderBytes)
    fail("request or response head longer than " + std::to_string(kMaxHeaderBytes) + " bytes");
  return std::nullopt;
}

}  // namespace metrack::lsl
