#pragma once
// An LSL stream's description (liblsl's stream_info, protocol 1.10): the XML that
// answers LSL:shortinfo (without <desc> contents) and LSL:fullinfo (with them), and
// the XPath query a resolver sends (docs/dev/decisions/0036-lsl-protocol-110.md).
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace metrack::lsl {

// The two channel formats metrack serves and reads; liblsl's others are refused.
enum class ChannelFormat { kFloat32, kString };

// XDF-style channel meta-data: <desc><channels><channel><label/><unit/><type/>...
struct ChannelMeta {
  std::string label;
  std::string unit;
  std::string type;
  std::vector<std::pair<std::string, std::string>> extra;  // further <name>value</name>
};

// The bounds a stream read from the network must keep (docs/user/lsl.md#bounds).
inline constexpr int kMaxChannels = 1024;
inline constexpr double kMaxRateHz = 100000.0;
inline constexpr std::size_t kMaxInfoBytes = 1 << 20;  // an XML message

struct StreamInfo {
  std::string name;
  std::string type;
  int channel_count = 0;
  double nominal_srate_hz = 0.0;  // 0: irregular rate (markers)
  ChannelFormat format = ChannelFormat::kFloat32;
  std::string source_id;
  int version = 110;  // protocol version times 100
  double created_at_s = 0.0;  // LSL clock (clock.h)
  std::string uid;
  std::string session_id = "default";
  std::string hostname;
  std::string v4address;
  std::uint16_t v4data_port = 0;
  std::uint16_t v4service_port = 0;
  std::string v6address;
  std::uint16_t v6data_port = 0;
  std::uint16_t v6service_port = 0;
  // <desc>: the channels (empty: none written) and top-level text fields.
  std::vector<ChannelMeta> channels;
  std::vector<std::pair<std::string, std::string>> desc_fields;
};

// liblsl's channel_format names ("float32", "string").
const char* format_name(ChannelFormat format);

// The XML of `info`: with_desc false gives the shortinfo message (an empty <desc/>),
// true the fullinfo message.
std::string to_xml(const StreamInfo& info, bool with_desc);

// Parses a shortinfo or fullinfo message. Throws metrack::Error naming the field and
// `origin` (e.g. "LSL reply from 127.0.0.1") when the XML is malformed, a field is
// missing or out of range, or the channel format is not float32/string; the bounds
// above apply (channel count <= kMaxChannels, rate <= kMaxRateHz).
StreamInfo parse_stream_info(const std::string& xml, const std::string& origin);

// True when the XPath predicate `query` holds for `info` (evaluated on <info>, as
// liblsl does); an empty query matches everything. A malformed query, one longer than
// kMaxQueryBytes or with predicates ([...]) nested deeper than kMaxQueryNesting matches
// nothing (liblsl's own queries have none; a deep one could take hours to evaluate).
inline constexpr std::size_t kMaxQueryBytes = 1024;
inline constexpr int kMaxQueryNesting = 2;
bool matches_query(const StreamInfo& info, const std::string& query);

// A new random UID in liblsl's form (8-4-4-4-12 hex digits).
std::string random_uid();

}  // namespace metrack::lsl
