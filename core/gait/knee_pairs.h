#pragma once
// Which pair of each leg is its knee-flexion proxy (docs/dev/architecture.md#gait-analysis): a node
// on the thigh and a node on the shank of the same leg, one an actuator and the other
// a sensor. Found from the nodes' placements ("right shank", "left thigh"),
// since names ("A0", "S1") say nothing about the body; or chosen by pair name.
#include <array>
#include <string>

#include "core/rig.h"

namespace metrack::gait {

struct KneePairs {
  // Pair names ("A1-S0") and their index in rig pair order (actuator-major,
  // as sessions store them), per leg: [0] left, [1] right (gait::index(Leg)).
  std::array<std::string, 2> names;
  std::array<int, 2> indices = {-1, -1};
  bool chosen = false;  // given by the caller rather than found from placements
};

// Index of pair "A-S" in rig pair order, -1 when the rig has no such pair.
int pair_index(const Rig& rig, const std::string& pair_name);

// The knee pairs from placements. Words are matched case-insensitively:
// "left"/"right", and "thigh" (or "upper leg") / "shank" (or "shin", "calf",
// "lower leg"). Throws metrack::Error naming the leg when no pair, or more
// than one, qualifies (then the caller has to choose).
KneePairs knee_pairs_from_placements(const Rig& rig);

// `left` and `right` override (pair names; empty = from placements). Throws
// naming a pair the rig does not have, or the same pair for both legs.
KneePairs choose_knee_pairs(const Rig& rig, const std::string& left = {},
                            const std::string& right = {});

// Which node of knee pair `pair_index` (rig pair order) is on the thigh, from
// the placements: true when the actuator is on the thigh and the sensor on the
// shank. Throws metrack::Error naming the pair when the placements do not put
// one node on a thigh and the other on a shank (the knee angles need to know).
bool actuator_on_thigh(const Rig& rig, int pair_index);

}  // namespace metrack::gait
