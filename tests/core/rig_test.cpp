#include "core/rig.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "core/sim/hardware.h"

namespace metrack {
namespace {

std::string error_of(const Rig& rig) {
  try {
    validate_rig(rig);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(Rig, DefaultRigIsValidWithoutWarnings) {
  const Rig rig = sim::default_rig();
  EXPECT_TRUE(validate_rig(rig).empty());
  EXPECT_EQ(rig.required_input_channels(), 18);
  EXPECT_EQ(rig.required_output_channels(), 6);
  EXPECT_EQ(rig.coil_count(), 6);
  EXPECT_EQ(rig.pair_name(1, 2), "A1-S2");
}

TEST(Rig, ChannelUsedTwiceNamesBothPlaces) {
  Rig rig = sim::default_rig();
  rig.sensors[1].elements[2].input_channel = 12;  // a shunt's channel
  const std::string msg = error_of(rig);
  EXPECT_NE(msg.find("channel 12 already used"), std::string::npos) << msg;
  EXPECT_NE(msg.find("sensors[1].elements[2].input_channel"), std::string::npos) << msg;
  EXPECT_NE(msg.find("actuators[0].coils[0].current_channel"), std::string::npos) << msg;
}

TEST(Rig, TwoCoilsOnOneCarrierIsAnError) {
  Rig rig = sim::default_rig();
  rig.actuators[1].coils[0].frequency_hz = 7425.0;
  const std::string msg = error_of(rig);
  EXPECT_NE(msg.find("actuators[1].coils[0].frequency_hz"), std::string::npos) << msg;
  EXPECT_NE(msg.find("carrier of actuators[0].coils[0]"), std::string::npos) << msg;
}

TEST(Rig, NonPositiveConstantsAreErrors) {
  {
    Rig rig = sim::default_rig();
    rig.actuators[0].coils[1].moment_per_ampere_m2 = 0.0;
    EXPECT_NE(error_of(rig).find("actuators[0].coils[1].moment_per_ampere_m2"), std::string::npos);
  }
  {
    Rig rig = sim::default_rig();
    rig.sensors[3].elements[0].sensitivity_v_per_t = -5;
    EXPECT_NE(error_of(rig).find("sensors[3].elements[0].sensitivity_v_per_t"), std::string::npos);
  }
  {
    Rig rig = sim::default_rig();
    rig.shunt_ohm = 0;
    EXPECT_NE(error_of(rig).find("shunt_ohm"), std::string::npos);
  }
  {
    Rig rig = sim::default_rig();
    rig.sensors[0].elements[0].bandwidth_hz = 0;
    EXPECT_NE(error_of(rig).find("bandwidth_hz"), std::string::npos);
  }
}

TEST(Rig, CarrierNotWholeCyclesInWindowWarns) {
  Rig rig = sim::default_rig();
  rig.actuators[0].coils[2].frequency_hz = 7530.0;  // 301.2 cycles in 1920 samples
  const auto warnings = validate_rig(rig);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("actuators[0].coils[2].frequency_hz"), std::string::npos);
  EXPECT_NE(warnings[0].find("not a whole number"), std::string::npos);
}

TEST(Rig, CarrierPhaseCountMustMatchCoils) {
  Rig rig = sim::default_rig();
  rig.sensors[0].elements[1].carrier_phase_rad = std::vector<double>{0.1, 0.2};
  EXPECT_NE(error_of(rig).find("carrier_phase_deg"), std::string::npos);
}

}  // namespace
}  // namespace metrack
