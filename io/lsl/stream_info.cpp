#include "io/lsl/stream_info.h"

#include <cmath>
#include <cstdio>
#include <locale>
#include <random>
#include <sstream>

#include <pugixml.hpp>

#include "core/error.h"

namespace metrack::lsl {
namespace {

// Numbers as liblsl writes them: the classic locale, round-trip precision.
std::string number_text(double v) {
  std::ostringstream os;
  os.imbue(std::locale::classic());
  os.precision(17);
  os << v;
  return os.str();
}

void add_text(pugi::xml_node parent, const char* name, const std::string& value) {
  parent.append_child(name).append_child(pugi::node_pcdata).set_value(value.c_str());
}

[[noreturn]] void fail(const std::string& origin, const std::string& what) {
  throw Error(origin + ": " + what);
}

std::string text_of(pugi::xml_node info, const char* name) {
  return info.child(name).text().get();
}

// A whole number in [lo, hi] from <name>; liblsl's fields are plain decimal text.
long bounded_int(pugi::xml_node info, const char* name, long lo, long hi, const std::string& origin) {
  const std::string text = text_of(info, name);
  if (text.empty()) fail(origin, std::string("stream info has no <") + name + ">");
  std::size_t used = 0;
  long v = 0;
  try {
    v = std::stol(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || v < lo || v > hi)
    fail(origin, std::string("stream info <") + name + "> is '" + text.substr(0, 40) +
                     "', not a whole number in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return v;
}

double finite_number(pugi::xml_node info, const char* name, double lo, double hi,
                     const std::string& origin) {
  const std::string text = text_of(info, name);
  std::istringstream is(text);
  is.imbue(std::locale::classic());
  double v = NAN;
  is >> v;
  if (text.empty() || is.fail() || !std::isfinite(v) || v < lo || v > hi)
    fail(origin, std::string("stream info <") + name + "> is '" + text.substr(0, 40) +
                     "', not a number in [" + number_text(lo) + ", " + number_text(hi) + "]");
  return v;
}

}  // namespace

const char* format_name(ChannelFormat format) {
  return format == ChannelFormat::kString ? "string" : "float32";
}

std::string to_xml(const StreamInfo& info, bool with_desc) {
  pugi::xml_document doc;
  pugi::xml_node root = doc.append_child("info");
  add_text(root, "name", info.name);
  add_text(root, "type", info.type);
  add_text(root, "channel_count", std::to_string(info.channel_count));
  add_text(root, "channel_format", format_name(info.format));
  add_text(root, "source_id", info.source_id);
  add_text(root, "nominal_srate", number_text(info.nominal_srate_hz));
  add_text(root, "version", number_text(info.version / 100.0));
  add_text(root, "created_at", number_text(info.created_at_s));
  add_text(root, "uid", info.uid);
  add_text(root, "session_id", info.session_id);
  add_text(root, "hostname", info.hostname);
  add_text(root, "v4address", info.v4address);
  add_text(root, "v4data_port", std::to_string(info.v4data_port));
  add_text(root, "v4service_port", std::to_string(info.v4service_port));
  add_text(root, "v6address", info.v6address);
  add_text(root, "v6data_port", std::to_string(info.v6data_port));
  add_text(root, "v6service_port", std::to_string(info.v6service_port));
  pugi::xml_node desc = root.append_child("desc");
  if (with_desc) {
    if (!info.channels.empty()) {
      pugi::xml_node channels = desc.append_child("channels");
      for (const ChannelMeta& c : info.channels) {
        pugi::xml_node ch = channels.append_child("channel");
        add_text(ch, "label", c.label);
        add_text(ch, "unit", c.unit);
        add_text(ch, "type", c.type);
        for (const auto& [key, value] : c.extra) add_text(ch, key.c_str(), value);
      }
    }
    for (const auto& [key, value] : info.desc_fields) add_text(desc, key.c_str(), value);
  }
  std::ostringstream os;
  doc.save(os, "\t", pugi::format_default, pugi::encoding_utf8);
  return os.str();
}

StreamInfo parse_stream_info(const std::string& xml, const std::string& origin) {
  if (xml.size() > kMaxInfoBytes)
    fail(origin, "stream info of " + std::to_string(xml.size()) + " bytes (more than " +
                     std::to_string(kMaxInfoBytes) + ")");
  pugi::xml_document doc;
  const pugi::xml_parse_result parsed = doc.load_buffer(xml.data(), xml.size());
  if (!parsed)
    fail(origin, std::string("stream info is not XML (") + parsed.description() + " at byte " +
                     std::to_string(parsed.offset) + ")");
  const pugi::xml_node root = doc.child("info");
  if (!root) fail(origin, "stream info has no <info> element");
  StreamInfo info;
  info.name = text_of(root, "name");
  if (info.name.empty()) fail(origin, "stream info has an empty <name>");
  info.type = text_of(root, "type");
  info.channel_count = static_cast<int>(bounded_int(root, "channel_count", 1, kMaxChannels, origin));
  info.nominal_srate_hz = finite_number(root, "nominal_srate", 0.0, kMaxRateHz, origin);
  const std::string fmt = text_of(root, "channel_format");
  if (fmt == "float32")
    info.format = ChannelFormat::kFloat32;
  else if (fmt == "string")
    info.format = ChannelFormat::kString;
  else
    fail(origin, "stream '" + info.name + "' has channel format '" + fmt.substr(0, 40) +
                     "' (metrack reads float32 and string)");
  info.source_id = text_of(root, "source_id");
  info.version = static_cast<int>(std::lround(finite_number(root, "version", 0.01, 100.0, origin) * 100));
  info.created_at_s = finite_number(root, "created_at", -1e12, 1e12, origin);
  info.uid = text_of(root, "uid");
  if (info.uid.empty()) fail(origin, "stream '" + info.name + "' has an empty <uid>");
  info.session_id = text_of(root, "session_id");
  info.hostname = text_of(root, "hostname");
  info.v4address = text_of(root, "v4address");
  info.v4data_port = static_cast<std::uint16_t>(bounded_int(root, "v4data_port", 0, 65535, origin));
  info.v4service_port = static_cast<std::uint16_t>(bounded_int(root, "v4service_port", 0, 65535, origin));
  info.v6address = text_of(root, "v6address");
  info.v6data_port = static_cast<std::uint16_t>(bounded_int(root, "v6data_port", 0, 65535, origin));
  info.v6service_port = static_cast<std::uint16_t>(bounded_int(root, "v6service_port", 0, 65535, origin));
  const pugi::xml_node desc = root.child("desc");
  for (pugi::xml_node ch : desc.child("channels").children("channel")) {
    if (info.channels.size() >= static_cast<std::size_t>(info.channel_count))
      fail(origin, "stream '" + info.name + "' describes more channels than its channel_count " +
                       std::to_string(info.channel_count));
    ChannelMeta meta;
    for (pugi::xml_node field : ch.children()) {
      const std::string key = field.name();
      const std::string value = field.text().get();
      if (key == "label")
        meta.label = value;
      else if (key == "unit")
        meta.unit = value;
      else if (key == "type")
        meta.type = value;
      else if (!key.empty())
        meta.extra.emplace_back(key, value);
    }
    info.channels.push_back(std::move(meta));
  }
  for (pugi::xml_node field : desc.children()) {
    const std::string key = field.name();
    if (key.empty() || key == "channels" || field.first_child().type() != pugi::node_pcdata) continue;
    info.desc_fields.emplace_back(key, field.text().get());
  }
  return info;
}

bool matches_query(const StreamInfo& info, const std::string& query) {
  if (query.empty()) return true;
  if (query.size() > kMaxQueryBytes) return false;
  // Predicates nested deeper than kMaxQueryNesting could cost (nodes)^depth to
  // evaluate: a query from anyone on the network must not stall the outlet's thread.
  int depth = 0;
  char quote = 0;  // inside a string literal: brackets there are text
  for (char c : query) {
    if (quote) {
      if (c == quote) quote = 0;
    } else if (c == '\'' || c == '"') {
      quote = c;
    } else if (c == '[') {
      if (++depth > kMaxQueryNesting) return false;
    } else if (c == ']') {
      --depth;
    }
  }
  const std::string xml = to_xml(info, true);
  pugi::xml_document doc;
  if (!doc.load_buffer(xml.data(), xml.size())) return false;
  try {
    const pugi::xpath_query q(query.c_str());
    return q.evaluate_boolean(doc.first_child());
  } catch (const pugi::xpath_exception&) {
    return false;
  } catch (const std::bad_alloc&) {
    return false;
  }
}

std::string random_uid() {
  std::random_device rd;
  std::mt19937_64 gen((static_cast<std::uint64_t>(rd()) << 32) ^ rd());
  std::uniform_int_distribution<int> hex(0, 15);
  std::string uid;
  for (int group : {8, 4, 4, 4, 12}) {
    if (!uid.empty()) uid += '-';
    for (int k = 0; k < group; ++k) uid += "0123456789abcdef"[hex(gen)];
  }
  return uid;
}

}  // namespace metrack::lsl
