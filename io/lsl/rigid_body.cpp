#include "io/lsl/rigid_body.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <limits>
#include <map>

#include "core/error.h"
#include "core/plausible_range.h"

namespace metrack::lsl {
namespace {

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string trimmed(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t\r\n") - b + 1);
}

std::string extra_of(const ChannelMeta& c, const char* key) {
  for (const auto& [k, v] : c.extra)
    if (k == key) return trimmed(v);
  return "";
}

// Which slot of a body a channel type fills: 0-2 position x/y/z, 3-6 quaternion w/x/y/z,
// -1 another channel (ignored).
int slot_of(const std::string& type) {
  static const std::map<std::string, int> slots = {
      {"positionx", 0},    {"positiony", 1},    {"positionz", 2},    {"orientationa", 3},
      {"orientationb", 4}, {"orientationc", 5}, {"orientationd", 6}, {"orientationw", 3},
      {"orientationx", 4}, {"orientationy", 5}, {"orientationz", 6}, {"quaternionw", 3},
      {"quaternionx", 4},  {"quaterniony", 5},  {"quaternionz", 6}};
  const auto it = slots.find(lower(trimmed(type)));
  return it == slots.end() ? -1 : it->second;
}

// Metres per unit, or NaN for a unit metrack does not know.
double metres_per(const std::string& unit) {
  const std::string u = lower(trimmed(unit));
  if (u == "m" || u == "meter" || u == "meters" || u == "metre" || u == "metres") return 1.0;
  if (u == "cm" || u == "centimeter" || u == "centimeters" || u == "centimetre" || u == "centimetres")
    return 1e-2;
  if (u == "mm" || u == "millimeter" || u == "millimeters" || u == "millimetre" || u == "millimetres")
    return 1e-3;
  return std::numeric_limits<double>::quiet_NaN();
}

std::string body_of(const ChannelMeta& c) {
  for (const char* key : {"object", "rigid_body", "marker"}) {
    const std::string v = extra_of(c, key);
    if (!v.empty()) return v;
  }
  const std::string label = trimmed(c.label);
  const std::size_t cut = label.rfind('_');
  return cut == std::string::npos || cut == 0 ? "" : label.substr(0, cut);
}

}  // namespace

int RigidBodyLayout::body_index(const std::string& name) const {
  for (std::size_t b = 0; b < bodies.size(); ++b)
    if (bodies[b].name == name) return static_cast<int>(b);
  return -1;
}

RigidBodyLayout parse_rigid_body_layout(const StreamInfo& info, const std::string& origin) {
  if (info.format != ChannelFormat::kFloat32)
    throw Error(origin + ": channel_format " + format_name(info.format) +
                ": a rigid-body stream must be float32");
  if (!(info.nominal_srate_hz >= 0.0 && info.nominal_srate_hz <= kMaxMocapRateHz))
    throw Error(origin + ": nominal_srate " + std::to_string(info.nominal_srate_hz) +
                " Hz is above the " + std::to_string(static_cast<int>(kMaxMocapRateHz)) +
                " Hz metrack takes from motion capture");
  if (info.channels.empty())
    throw Error(origin + ": no <desc><channels>: metrack needs each channel's type (PositionX, ...) "
                "and body (XDF's MoCap meta-data) to read rigid bodies");
  if (static_cast<int>(info.channels.size()) != info.channel_count)
    throw Error(origin + ": its <desc> describes " + std::to_string(info.channels.size()) +
                " channels, its channel_count says " + std::to_string(info.channel_count));
  RigidBodyLayout layout;
  for (std::size_t k = 0; k < info.channels.size(); ++k) {
    const ChannelMeta& c = info.channels[k];
    const int slot = slot_of(c.type);
    if (slot < 0) continue;
    const std::string where = origin + ": channel " + std::to_string(k) + " ('" + c.label + "')";
    const std::string name = body_of(c);
    if (name.empty()) throw Error(where + ": names no body (<object>, or a label BODY_AXIS)");
    int b = layout.body_index(name);
    if (b < 0) {
      if (static_cast<int>(layout.bodies.size()) == kMaxRigidBodies)
        throw Error(origin + ": more than " + std::to_string(kMaxRigidBodies) + " rigid bodies");
      layout.bodies.push_back({});
      layout.bodies.back().name = name;
      layout.bodies.back().metres_per_unit = std::numeric_limits<double>::quiet_NaN();
      b = static_cast<int>(layout.bodies.size()) - 1;
    }
    RigidBodyChannels& body = layout.bodies[static_cast<std::size_t>(b)];
    std::array<int*, 7> slots{&body.x, &body.y, &body.z, &body.qw, &body.qx, &body.qy, &body.qz};
    if (*slots[static_cast<std::size_t>(slot)] >= 0)
      throw Error(where + ": body '" + name + "' has a second " + c.type + " channel");
    *slots[static_cast<std::size_t>(slot)] = static_cast<int>(k);
    if (slot < 3) {
      const double m = metres_per(c.unit);
      if (!std::isfinite(m))
        throw Error(where + ": position unit '" + c.unit + "' (metrack reads metres, centimetres, millimetres)");
      if (std::isfinite(body.metres_per_unit) && body.metres_per_unit != m)
        throw Error(where + ": body '" + name + "' has positions in two units");
      body.metres_per_unit = m;
    }
  }
  if (layout.bodies.empty())
    throw Error(origin + ": no channel of type PositionX/Y/Z: not a rigid-body stream");
  for (const RigidBodyChannels& b : layout.bodies) {
    if (b.x < 0 || b.y < 0 || b.z < 0)
      throw Error(origin + ": body '" + b.name + "' lacks one of PositionX, PositionY, PositionZ");
    const int quaternion = (b.qw >= 0) + (b.qx >= 0) + (b.qy >= 0) + (b.qz >= 0);
    if (quaternion != 0 && quaternion != 4)
      throw Error(origin + ": body '" + b.name + "' has " + std::to_string(quaternion) +
                  " of the 4 quaternion channels");
  }
  return layout;
}

RigidBodyMap parse_rigid_body_map(const std::string& text) {
  RigidBodyMap map;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = text.find(',', start);
    const std::string entry = trimmed(text.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
    const std::size_t eq = entry.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == entry.size() || entry.find('=', eq + 1) != std::string::npos)
      throw Error("--lsl-map: '" + entry + "' is not BODY=NODE (e.g. RB1=A0,RB2=S0)");
    const std::string body = trimmed(entry.substr(0, eq)), node = trimmed(entry.substr(eq + 1));
    for (const auto& [b, n] : map) {
      if (b == body) throw Error("--lsl-map: body '" + body + "' is mapped twice");
      if (n == node) throw Error("--lsl-map: node '" + node + "' is mapped twice");
    }
    map.emplace_back(body, node);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return map;
}

std::string format_rigid_body_map(const RigidBodyMap& map) {
  std::string out;
  for (const auto& [b, n] : map) out += (out.empty() ? "" : ",") + b + "=" + n;
  return out;
}

std::vector<int> mapped_bodies(const RigidBodyLayout& layout, const RigidBodyMap& map,
                               const std::string& origin) {
  std::vector<int> out;
  for (const auto& [body, node] : map) {
    const int b = layout.body_index(body);
    if (b < 0) {
      std::string names;
      for (const RigidBodyChannels& c : layout.bodies) names += (names.empty() ? "" : ", ") + c.name;
      throw Error(origin + ": has no rigid body '" + body + "' (mapped to " + node + "); it has " + names);
    }
    out.push_back(b);
  }
  return out;
}

void decode_rigid_bodies(const RigidBodyLayout& layout, const std::vector<int>& bodies,
                         const std::vector<float>& values, RigidBodyPoses& out,
                         const std::string& origin) {
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  out.position_m.resize(bodies.size());
  out.orientation.resize(bodies.size());
  for (std::size_t m = 0; m < bodies.size(); ++m) {
    const RigidBodyChannels& b = layout.bodies.at(static_cast<std::size_t>(bodies[m]));
    const auto at = [&](int channel) -> double {
      if (channel < 0 || static_cast<std::size_t>(channel) >= values.size())
        throw Error(origin + ": a sample of " + std::to_string(values.size()) +
                    " values, fewer than the stream's channels");
      const double v = values[static_cast<std::size_t>(channel)];
      if (std::isinf(v)) throw Error(origin + ": body '" + b.name + "': an infinite value");
      return v;
    };
    const Eigen::Vector3d p(at(b.x), at(b.y), at(b.z));
    const int nans = std::isnan(p.x()) + std::isnan(p.y()) + std::isnan(p.z());
    if (nans != 0 && nans != 3)
      throw Error(origin + ": body '" + b.name + "': a position with " + std::to_string(nans) +
                  " of 3 coordinates NaN");
    if (nans == 3) {
      out.position_m[m] = Eigen::Vector3d::Constant(nan);
      out.orientation[m] = Eigen::Quaterniond(nan, nan, nan, nan);
      continue;
    }
    out.position_m[m] = p * b.metres_per_unit;
    for (int axis = 0; axis < 3; ++axis)
      if (!in_range(range::kPositionM, out.position_m[m][axis]))
        throw Error(origin + ": body '" + b.name + "': position " + std::to_string(out.position_m[m][axis]) +
                    " m is outside " + describe_range(range::kPositionM));
    if (!b.has_orientation()) {
      out.orientation[m] = Eigen::Quaterniond(nan, nan, nan, nan);
      continue;
    }
    const Eigen::Quaterniond q(at(b.qw), at(b.qx), at(b.qy), at(b.qz));
    const int qnans = std::isnan(q.w()) + std::isnan(q.x()) + std::isnan(q.y()) + std::isnan(q.z());
    if (qnans == 4) {
      out.orientation[m] = q;
      continue;
    }
    if (qnans != 0)
      throw Error(origin + ": body '" + b.name + "': a quaternion with " + std::to_string(qnans) + " of 4 parts NaN");
    if (!(std::abs(q.norm() - 1.0) <= kQuaternionNormTolerance))
      throw Error(origin + ": body '" + b.name + "': a quaternion of norm " + std::to_string(q.norm()) +
                  " (a rotation has norm 1)");
    out.orientation[m] = q.normalized();
  }
}

}  // namespace metrack::lsl
