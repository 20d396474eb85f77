#pragma once
// A motion-capture stream of rigid bodies read as the optical reference
// (docs/user/lsl.md#reference-from-motion-capture, docs/dev/decisions/0042-lsl-reference-in.md):
// which channels of the stream's <desc> hold which body's position and quaternion, the
// mapping of bodies to rig nodes ("RB1=A0,RB2=S0"), and the checks of each sample.
// Pure functions of the stream info and the sample values: no sockets (the inlet
// reads, reference_inlet.h collects); every parser of network input has a fuzz target.
//
// Channel conventions accepted (XDF's MoCap meta-data, as Qualisys' and OptiTrack's LSL
// apps publish): every channel has <type> PositionX/Y/Z, OrientationA/B/C/D (a quaternion,
// A its real part) or OrientationW/X/Y/Z / QuaternionW/X/Y/Z; the body it belongs to is
// its <object> (Qualisys), <rigid_body> or <marker> (XDF), else the label before its last
// '_' ("RB1_X"). Positions need a <unit>: metres, centimetres or millimetres (any
// spelling of those: m, cm, mm, meters, millimeters, ...). Other channels (Euler angles,
// marker residuals) are ignored. A body has either every quaternion channel or none.
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "io/lsl/stream_info.h"

namespace metrack::lsl {

// Bounds of a rigid-body stream (docs/user/lsl.md#bounds), on top of stream_info.h's.
inline constexpr int kMaxRigidBodies = 64;
inline constexpr double kMaxMocapRateHz = 2000.0;
// A quaternion whose norm is off 1 by more than this is malformed (float32 keeps
// about 1e-7; mocap software normalizes).
inline constexpr double kQuaternionNormTolerance = 1e-3;

struct RigidBodyChannels {
  std::string name;
  int x = -1, y = -1, z = -1;             // channel indices of the position
  int qw = -1, qx = -1, qy = -1, qz = -1;  // of the quaternion; all -1 when none
  double metres_per_unit = 1.0;
  bool has_orientation() const { return qw >= 0; }
};

struct RigidBodyLayout {
  std::vector<RigidBodyChannels> bodies;  // in the order of their first channel
  int body_index(const std::string& name) const;  // -1 if absent
};

// The bodies of `info` (a fullinfo, with <desc>). Throws metrack::Error naming `origin`
// and the channel when the stream is not float32, has more than kMaxRigidBodies bodies
// or a rate above kMaxMocapRateHz, when its <desc> describes another number of channels
// than its channel_count, a body lacks one of x/y/z or some of its quaternion, a
// position has no known unit, or no channel is a position.
RigidBodyLayout parse_rigid_body_layout(const StreamInfo& info, const std::string& origin);

// "RB1=A0,RB2=S0" -> {{"RB1","A0"},{"RB2","S0"}}. Throws naming the entry when one is not
// BODY=NODE, is empty, or repeats a body or a node.
using RigidBodyMap = std::vector<std::pair<std::string, std::string>>;
RigidBodyMap parse_rigid_body_map(const std::string& text);
std::string format_rigid_body_map(const RigidBodyMap& map);

// One sample of the mapped bodies, in map order: positions in metres (NaN: the body is
// not seen in this sample, all of its position channels NaN), orientations (NaN when
// unseen or when the stream has no quaternion for it).
struct RigidBodyPoses {
  std::vector<Eigen::Vector3d> position_m;
  std::vector<Eigen::Quaterniond> orientation;
};

// Checks the mapping against the layout: throws naming the body the stream lacks.
// Returns the body index of each map entry.
std::vector<int> mapped_bodies(const RigidBodyLayout& layout, const RigidBodyMap& map,
                               const std::string& origin);

// Decodes one sample (values.size() must be the stream's channel count). Throws
// metrack::Error naming `origin`, the body and the value when the sample breaks the
// stream's info: a wrong number of values, an infinite value, a position partly NaN
// or outside core/plausible_range.h's position range, a quaternion partly NaN or of a
// norm off 1 by more than kQuaternionNormTolerance on a seen body.
void decode_rigid_bodies(const RigidBodyLayout& layout, const std::vector<int>& bodies,
                         const std::vector<float>& values, RigidBodyPoses& out,
                         const std::string& origin);

}  // namespace metrack::lsl
