// Knee pairs from the rig's placements (issue 12): the simulated rig puts A0
// on the right shank, A1 on the left shank, S0 on the left thigh and S1 on the
// right thigh (core/sim/hardware.cpp, core/sim/motion.h).
#include "core/gait/knee_pairs.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "core/gait/gait_analysis.h"
#include "core/sim/hardware.h"

namespace metrack::gait {
namespace {

TEST(KneePairs, TheDefaultRigsThighShankPairsOfEachLeg) {
  const Rig rig = sim::default_rig();
  const KneePairs k = knee_pairs_from_placements(rig);
  EXPECT_EQ(k.names[index(Leg::kLeft)], "A1-S0");
  EXPECT_EQ(k.names[index(Leg::kRight)], "A0-S1");
  // Rig pair order is actuator-major over four sensors: A1-S0 is pair 4.
  EXPECT_EQ(k.indices[index(Leg::kLeft)], 4);
  EXPECT_EQ(k.indices[index(Leg::kRight)], 1);
  EXPECT_FALSE(k.chosen);
  EXPECT_EQ(rig.pair_name(1, 0), "A1-S0");
}

TEST(KneePairs, PlacementWordsAreWholeWordsAnyCaseAndEitherNodeMayBeTheThigh) {
  Rig rig = sim::default_rig();
  rig.actuators[0].placement = "Right THIGH, lateral";
  rig.actuators[1].placement = "left upper leg";
  rig.sensors[0].placement = "left Calf";
  rig.sensors[1].placement = "right shin";
  rig.sensors[2].placement = "upright stand";  // not "right"
  rig.sensors[3].placement = "stand";
  const KneePairs k = knee_pairs_from_placements(rig);
  EXPECT_EQ(k.names[index(Leg::kLeft)], "A1-S0");
  EXPECT_EQ(k.names[index(Leg::kRight)], "A0-S1");
}

TEST(KneePairs, AnOverrideWinsAndIsChecked) {
  const Rig rig = sim::default_rig();
  const KneePairs k = choose_knee_pairs(rig, "A1-S3", "A0-S2");
  EXPECT_EQ(k.names[index(Leg::kLeft)], "A1-S3");
  EXPECT_EQ(k.indices[index(Leg::kLeft)], 7);
  EXPECT_EQ(k.indices[index(Leg::kRight)], 2);
  EXPECT_TRUE(k.chosen);
  // One leg chosen, the other from placements.
  EXPECT_EQ(choose_knee_pairs(rig, "", "A0-S2").names[index(Leg::kLeft)], "A1-S0");
  EXPECT_THROW(choose_knee_pairs(rig, "A9-S0", ""), Error);
  EXPECT_THROW(choose_knee_pairs(rig, "A0-S1", "A0-S1"), Error);
}

TEST(KneePairs, WithoutOrWithAmbiguousPlacementsTheCallerMustChoose) {
  Rig rig = sim::default_rig();
  for (Actuator& a : rig.actuators) a.placement.clear();
  try {
    knee_pairs_from_placements(rig);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("left leg"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("choose"), std::string::npos) << e.what();
  }
  EXPECT_EQ(choose_knee_pairs(rig, "A1-S0", "A0-S1").names[1], "A0-S1");
  rig = sim::default_rig();
  rig.sensors[2].placement = "right thigh, front";  // two right-thigh sensors
  EXPECT_THROW(knee_pairs_from_placements(rig), Error);
}

}  // namespace
}  // namespace metrack::gait
