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

// Values no hardware has: each is refused naming the key path, the value and
// the plausible range of core/plausible_range.h.
TEST(Rig, PhysicallyAbsurdValuesAreRefusedWithTheirRange) {
  struct Case {
    const char* path;
    double value;
    const char* range;
    void (*set)(Rig&, double);
  };
  const Case cases[] = {
      {"sensors[0].elements[0].center_frequency_hz", 1e-300, "[10, 192000] Hz",
       [](Rig& r, double v) { r.sensors[0].elements[0].center_frequency_hz = v; }},
      {"sensors[1].elements[2].bandwidth_hz", 4.9e-324, "[0.01, 20000] Hz",
       [](Rig& r, double v) { r.sensors[1].elements[2].bandwidth_hz = v; }},
      {"sensors[2].elements[1].bandwidth_hz", 1e-300, "[0.01, 20000] Hz",
       [](Rig& r, double v) { r.sensors[2].elements[1].bandwidth_hz = v; }},
      {"sensors[3].elements[0].sensitivity_v_per_t", 1e308, "[0.001, 1000000000] V/T",
       [](Rig& r, double v) { r.sensors[3].elements[0].sensitivity_v_per_t = v; }},
      {"sensors[0].elements[1].gain_db", -1e308, "[-120, 0] dB",
       [](Rig& r, double v) { r.sensors[0].elements[1].gain_db = v; }},
      {"actuators[0].coils[1].moment_per_ampere_m2", 1e29, "[1e-06, 100] m^2",
       [](Rig& r, double v) { r.actuators[0].coils[1].moment_per_ampere_m2 = v; }},
      {"actuators[1].coils[2].frequency_hz", 4.9e-324, "[1, 192000] Hz",
       [](Rig& r, double v) { r.actuators[1].coils[2].frequency_hz = v; }},
      {"actuators[1].drive_rms_v", 1e308, "[0, 100] V",
       [](Rig& r, double v) { r.actuators[1].drive_rms_v = v; }},
      {"shunt_ohm", 1e308, "[0.0001, 10000] ohm", [](Rig& r, double v) { r.shunt_ohm = v; }},
      {"input_full_scale_v", 1e308, "[0.001, 100] V",
       [](Rig& r, double v) { r.input_full_scale_v = v; }},
      {"output_full_scale_v", 1e-9, "[0.001, 100] V",
       [](Rig& r, double v) { r.output_full_scale_v = v; }},
      {"sample_rate_hz", 1e300, "[8000, 384000] Hz",
       [](Rig& r, double v) { r.sample_rate_hz = v; }},
      {"frame_size", 1, "[16, 8192] samples",
       [](Rig& r, double v) { r.frame_size = static_cast<int>(v); }},
      {"frame_size", 65536, "[16, 8192] samples",
       [](Rig& r, double v) { r.frame_size = static_cast<int>(v); }},
  };
  for (const Case& c : cases) {
    Rig rig = sim::default_rig();
    c.set(rig, c.value);
    const std::string msg = error_of(rig);
    EXPECT_EQ(msg.rfind(std::string(c.path) + ": ", 0), 0u) << c.path << ": " << msg;
    EXPECT_NE(msg.find("outside the plausible range"), std::string::npos) << c.path << ": " << msg;
    EXPECT_NE(msg.find(c.range), std::string::npos) << c.path << ": " << msg;
  }
}

TEST(Rig, CarrierPhasesAreCheckedInDegrees) {
  Rig rig = sim::default_rig();
  std::vector<double> rad(6, -1.5);
  rad[4] = 1e308;
  rig.sensors[0].elements[1].carrier_phase_rad = rad;
  const std::string msg = error_of(rig);
  EXPECT_EQ(msg.rfind("sensors[0].elements[1].carrier_phase_deg[4]: ", 0), 0u) << msg;
  EXPECT_NE(msg.find("[-720, 720] deg"), std::string::npos) << msg;
  rad[4] = 12.0;  // 687.5 deg: two turns are allowed
  rig.sensors[0].elements[1].carrier_phase_rad = rad;
  EXPECT_EQ(error_of(rig), "");
  rad[4] = 12.6;  // 721.9 deg
  rig.sensors[0].elements[1].carrier_phase_rad = rad;
  EXPECT_NE(error_of(rig).find("carrier_phase_deg[4]"), std::string::npos);
}

TEST(Rig, TheRangeTableBoundsAreAcceptedAtTheEdge) {
  Rig rig = sim::default_rig();
  rig.frame_size = 16;
  EXPECT_EQ(error_of(rig), "");
  rig.frame_size = 8192;
  EXPECT_EQ(error_of(rig), "");
  rig.actuators[0].drive_rms_v = 0.0;  // inside [0, 100] V, but a coil switched off
  EXPECT_NE(error_of(rig).find("actuators[0].drive_rms_v"), std::string::npos);
}

}  // namespace
}  // namespace metrack
