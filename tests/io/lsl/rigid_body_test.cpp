// Reading a motion-capture stream of rigid bodies (io/lsl/rigid_body.h) without a
// network: the channel layouts of XDF's MoCap meta-data and Qualisys' LSL app, units,
// the body -> node map, and every check of a sample (NaN, infinity, quaternion norm,
// position range), against values worked out by hand.
#include "io/lsl/rigid_body.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "core/error.h"
#include "tests/support/temp_dir.h"

namespace metrack::lsl {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// A stream of `bodies` bodies, 7 channels each (x y z in `unit`, then qw qx qy qz),
// named by <object> as Qualisys' app does.
StreamInfo mocap(int bodies, const std::string& unit = "millimeters") {
  StreamInfo s;
  s.name = "Qualisys";
  s.type = "MoCap";
  s.nominal_srate_hz = 100.0;
  s.channel_count = 7 * bodies;
  for (int b = 0; b < bodies; ++b) {
    const std::string name = "RB" + std::to_string(b + 1);
    const char* types[] = {"PositionX", "PositionY", "PositionZ", "OrientationA", "OrientationB", "OrientationC", "OrientationD"};
    const char* axes[] = {"X", "Y", "Z", "QW", "QX", "QY", "QZ"};
    for (int k = 0; k < 7; ++k)
      s.channels.push_back({name + "_" + axes[k], k < 3 ? unit : "", types[k], {{"object", name}}});
  }
  return s;
}

TEST(RigidBodyLayout, ReadsPositionAndQuaternionChannelsPerBody) {
  const RigidBodyLayout l = parse_rigid_body_layout(mocap(2), "test");
  ASSERT_EQ(l.bodies.size(), 2u);
  EXPECT_EQ(l.bodies[1].name, "RB2");
  EXPECT_EQ(l.bodies[1].x, 7);
  EXPECT_EQ(l.bodies[1].z, 9);
  EXPECT_EQ(l.bodies[1].qw, 10);
  EXPECT_EQ(l.bodies[1].qz, 13);
  EXPECT_DOUBLE_EQ(l.bodies[0].metres_per_unit, 1e-3);
  EXPECT_EQ(l.body_index("RB2"), 1);
  EXPECT_EQ(l.body_index("RB3"), -1);
}

TEST(RigidBodyLayout, TakesTheBodyFromTheLabelAndIgnoresEulerAngles) {
  StreamInfo s;
  s.channel_count = 6;
  s.nominal_srate_hz = 120.0;
  const char* types[] = {"PositionX", "PositionY", "PositionZ", "OrientationR", "OrientationP", "OrientationH"};
  for (int k = 0; k < 6; ++k) s.channels.push_back({std::string("Wand_1_") + "xyzrph"[k], "m", types[k], {}});
  const RigidBodyLayout l = parse_rigid_body_layout(s, "test");
  ASSERT_EQ(l.bodies.size(), 1u);
  EXPECT_EQ(l.bodies[0].name, "Wand_1");  // the label before its last '_'
  EXPECT_FALSE(l.bodies[0].has_orientation());
  EXPECT_DOUBLE_EQ(l.bodies[0].metres_per_unit, 1.0);
}

TEST(RigidBodyLayout, RefusesStreamsThatAreNoRigidBodiesOrBreakTheBounds) {
  const auto refused = [](const StreamInfo& s) { return test::error_message([&] { parse_rigid_body_layout(s, "LSL stream 'm'"); }); };
  StreamInfo s = mocap(1);
  s.channel_count = 9;  // the desc describes 7
  EXPECT_NE(refused(s).find("describes 7 channels, its channel_count says 9"), std::string::npos) << refused(s);
  EXPECT_NE(refused(mocap(kMaxRigidBodies + 1)).find("more than 64 rigid bodies"), std::string::npos);
  EXPECT_NO_THROW(parse_rigid_body_layout(mocap(kMaxRigidBodies), "m"));
  s = mocap(1);
  s.nominal_srate_hz = 5000.0;
  EXPECT_NE(refused(s).find("5000"), std::string::npos);
  s = mocap(1);
  s.format = ChannelFormat::kString;
  EXPECT_NE(refused(s).find("float32"), std::string::npos);
  s = mocap(1, "inches");
  EXPECT_NE(refused(s).find("unit 'inches'"), std::string::npos) << refused(s);
  s = mocap(1);
  s.channels.resize(6);  // qz gone
  s.channel_count = 6;
  EXPECT_NE(refused(s).find("3 of the 4 quaternion channels"), std::string::npos) << refused(s);
  s = mocap(1);
  s.channels[1].type = "Residual";  // y gone
  EXPECT_NE(refused(s).find("lacks one of PositionX"), std::string::npos) << refused(s);
  s = mocap(1);
  s.channels.clear();
  EXPECT_NE(refused(s).find("no <desc><channels>"), std::string::npos);
}

TEST(RigidBodyMap, ParsesAndRefusesMaps) {
  const RigidBodyMap m = parse_rigid_body_map("RB1=A0, RB2 = S0");
  ASSERT_EQ(m.size(), 2u);
  EXPECT_EQ(m[1].first, "RB2");
  EXPECT_EQ(m[1].second, "S0");
  EXPECT_EQ(format_rigid_body_map(m), "RB1=A0,RB2=S0");
  for (const char* bad : {"", "RB1", "RB1=", "=A0", "RB1=A0=S0", "RB1=A0,RB1=S0", "RB1=A0,RB2=A0", "RB1=A0,"})
    EXPECT_THROW(parse_rigid_body_map(bad), Error) << bad;
  const RigidBodyLayout l = parse_rigid_body_layout(mocap(2), "m");
  EXPECT_EQ(mapped_bodies(l, m, "m"), (std::vector<int>{0, 1}));
  const std::string missing = test::error_message([&] { mapped_bodies(l, parse_rigid_body_map("RB3=A0"), "m"); });
  EXPECT_NE(missing.find("no rigid body 'RB3' (mapped to A0); it has RB1, RB2"), std::string::npos) << missing;
}

TEST(RigidBodySample, ConvertsUnitsAndKeepsOcclusionsAsMissing) {
  const RigidBodyLayout l = parse_rigid_body_layout(mocap(2), "m");
  const float h = static_cast<float>(std::sqrt(0.5));
  // RB1 at (1000, -250, 12.5) mm turned 90 degrees about z; RB2 not seen (all NaN).
  const std::vector<float> v = {1000.f, -250.f, 12.5f, h, 0.f, 0.f, h, kNaN, kNaN, kNaN, kNaN, kNaN, kNaN, kNaN};
  RigidBodyPoses p;
  decode_rigid_bodies(l, {1, 0}, v, p, "m");  // map order: RB2 first
  ASSERT_EQ(p.position_m.size(), 2u);
  EXPECT_TRUE(std::isnan(p.position_m[0].x()));
  EXPECT_TRUE(std::isnan(p.orientation[0].w()));
  EXPECT_DOUBLE_EQ(p.position_m[1].x(), 1.0);
  EXPECT_DOUBLE_EQ(p.position_m[1].y(), -0.25);
  EXPECT_DOUBLE_EQ(p.position_m[1].z(), 0.0125);
  const Eigen::Vector3d x_turned = p.orientation[1] * Eigen::Vector3d::UnitX();
  EXPECT_NEAR(x_turned.y(), 1.0, 1e-7);
}

TEST(RigidBodySample, RefusesSamplesThatBreakTheStreamsInfo) {
  const RigidBodyLayout l = parse_rigid_body_layout(mocap(1), "LSL stream 'm'");
  RigidBodyPoses p;
  const auto refused = [&](std::vector<float> v) {
    return test::error_message([&] { decode_rigid_bodies(l, {0}, v, p, "LSL stream 'm'"); });
  };
  const float inf = std::numeric_limits<float>::infinity();
  EXPECT_NE(refused({1, kNaN, 3, 1, 0, 0, 0}).find("1 of 3 coordinates NaN"), std::string::npos);
  EXPECT_NE(refused({1, 2, inf, 1, 0, 0, 0}).find("infinite"), std::string::npos);
  EXPECT_NE(refused({1, 2, 3, 2, 0, 0, 0}).find("quaternion of norm 2"), std::string::npos) << refused({1, 2, 3, 2, 0, 0, 0});
  EXPECT_NE(refused({1, 2, 3, 0, 0, 0, 0}).find("quaternion of norm 0"), std::string::npos);
  EXPECT_NE(refused({1, 2, 3, kNaN, 0, 0, 1}).find("1 of 4 parts NaN"), std::string::npos);
  EXPECT_NE(refused({2e6, 0, 0, 1, 0, 0, 0}).find("position 2000"), std::string::npos) << refused({2e6, 0, 0, 1, 0, 0, 0});
  EXPECT_NE(refused({1, 2, 3}).find("fewer than the stream's channels"), std::string::npos);
  // A quaternion off unit norm by float32 rounding only is fine; one unseen is missing.
  EXPECT_NO_THROW(decode_rigid_bodies(l, {0}, {1, 2, 3, 1.0004f, 0, 0, 0}, p, "m"));
  EXPECT_NO_THROW(decode_rigid_bodies(l, {0}, {1, 2, 3, kNaN, kNaN, kNaN, kNaN}, p, "m"));
  EXPECT_TRUE(std::isnan(p.orientation[0].w()));
  EXPECT_DOUBLE_EQ(p.position_m[0].z(), 0.003);
}

}  // namespace
}  // namespace metrack::lsl
