#include "core/gait/knee_pairs.h"

#include <algorithm>
#include <cctype>
#include <vector>

#include "core/error.h"
#include "core/gait/gait_analysis.h"

namespace metrack::gait {

namespace {

enum class Segment { kNone, kThigh, kShank };

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

bool has_word(const std::string& text, const std::string& word) {
  // Whole words only: "upright" is not "right".
  for (std::size_t at = text.find(word); at != std::string::npos; at = text.find(word, at + 1)) {
    const bool start = at == 0 || !std::isalpha(static_cast<unsigned char>(text[at - 1]));
    const std::size_t end = at + word.size();
    const bool stop = end == text.size() || !std::isalpha(static_cast<unsigned char>(text[end]));
    if (start && stop) return true;
  }
  return false;
}

Segment segment_of(const std::string& placement) {
  const std::string p = lower(placement);
  if (has_word(p, "thigh") || has_word(p, "upper leg")) return Segment::kThigh;
  if (has_word(p, "shank") || has_word(p, "shin") || has_word(p, "calf") ||
      has_word(p, "lower leg"))
    return Segment::kShank;
  return Segment::kNone;
}

bool on_side(const std::string& placement, Leg leg) {
  const std::string p = lower(placement);
  const bool left = has_word(p, "left"), right = has_word(p, "right");
  return leg == Leg::kLeft ? left && !right : right && !left;
}

}  // namespace

int pair_index(const Rig& rig, const std::string& pair_name) {
  const int sensors = static_cast<int>(rig.sensors.size());
  for (int a = 0; a < static_cast<int>(rig.actuators.size()); ++a)
    for (int s = 0; s < sensors; ++s)
      if (rig.pair_name(a, s) == pair_name) return a * sensors + s;
  return -1;
}

KneePairs knee_pairs_from_placements(const Rig& rig) {
  KneePairs out;
  for (Leg leg : kLegs) {
    std::vector<std::string> found;
    for (int a = 0; a < static_cast<int>(rig.actuators.size()); ++a) {
      const std::string& ap = rig.actuators[a].placement;
      if (!on_side(ap, leg)) continue;
      for (int s = 0; s < static_cast<int>(rig.sensors.size()); ++s) {
        const std::string& sp = rig.sensors[s].placement;
        if (!on_side(sp, leg)) continue;
        const Segment sa = segment_of(ap), ss = segment_of(sp);
        if (sa != Segment::kNone && ss != Segment::kNone && sa != ss)
          found.push_back(rig.pair_name(a, s));
      }
    }
    if (found.size() != 1) {
      std::string list;
      for (const std::string& f : found) list += (list.empty() ? "" : ", ") + f;
      throw Error(std::string("knee pair of the ") + to_string(leg) + " leg: " +
                  (found.empty() ? "no actuator-sensor pair of the rig is placed on the " +
                                       std::string(to_string(leg)) +
                                       " thigh and shank (placements); choose one"
                                 : "several pairs qualify (" + list + "); choose one"));
    }
    const auto i = static_cast<std::size_t>(index(leg));
    out.names[i] = found.front();
    out.indices[i] = pair_index(rig, found.front());
  }
  return out;
}

bool actuator_on_thigh(const Rig& rig, int pair_index) {
  const int sensors = static_cast<int>(rig.sensors.size());
  const int pairs = static_cast<int>(rig.actuators.size()) * sensors;
  if (pair_index < 0 || pair_index >= pairs)
    throw Error("knee pair: the rig has no pair number " + std::to_string(pair_index));
  const int a = pair_index / sensors, s = pair_index % sensors;
  const Segment sa = segment_of(rig.actuators[a].placement);
  const Segment ss = segment_of(rig.sensors[s].placement);
  if (sa == Segment::kNone || ss == Segment::kNone || sa == ss)
    throw Error("knee pair " + rig.pair_name(a, s) +
                ": the placements do not put one node on a thigh and the other on a shank "
                "(actuator \"" + rig.actuators[a].placement + "\", sensor \"" +
                rig.sensors[s].placement + "\"), so its knee angles are unknown");
  return sa == Segment::kThigh;
}

KneePairs choose_knee_pairs(const Rig& rig, const std::string& left, const std::string& right) {
  KneePairs out;
  if (left.empty() || right.empty()) out = knee_pairs_from_placements(rig);
  const std::array<std::string, 2> given = {left, right};
  for (Leg leg : kLegs) {
    const auto i = static_cast<std::size_t>(index(leg));
    if (given[i].empty()) continue;
    const int k = pair_index(rig, given[i]);
    if (k < 0)
      throw Error(std::string("knee pair of the ") + to_string(leg) + " leg: the rig has no pair " +
                  given[i]);
    out.names[i] = given[i];
    out.indices[i] = k;
    out.chosen = true;
  }
  if (out.indices[0] == out.indices[1])
    throw Error("knee pairs: both legs would use " + out.names[0]);
  return out;
}

}  // namespace metrack::gait
