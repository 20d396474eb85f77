// libFuzzer target: a rigid-body stream's fullinfo and samples -> metrack::lsl::
// parse_rigid_body_layout and decode_rigid_bodies (io/lsl/rigid_body.h). The input is
// the fullinfo XML up to "</info>", then float32 sample values (little-endian), one
// sample per channel_count values, every body mapped. What a layout accepts keeps the
// bounds; what a sample gives is a body unseen (NaN) or a position in range with a unit
// (or NaN) quaternion.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "core/plausible_range.h"
#include "io/lsl/rigid_body.h"
#include "tests/fuzz/fuzz_lsl_common.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace metrack::lsl;
  const std::string origin = "LSL stream 'fuzz'";
  const std::string input(reinterpret_cast<const char*>(data), size);
  const std::size_t end = input.find("</info>");
  const std::string xml = input.substr(0, end == std::string::npos ? input.size() : end + 7);
  try {
    const StreamInfo info = parse_stream_info(xml, origin);
    const RigidBodyLayout layout = parse_rigid_body_layout(info, origin);
    if (layout.bodies.empty() || static_cast<int>(layout.bodies.size()) > kMaxRigidBodies) __builtin_trap();
    std::vector<int> all;
    for (std::size_t b = 0; b < layout.bodies.size(); ++b) {
      const RigidBodyChannels& c = layout.bodies[b];
      for (int ch : {c.x, c.y, c.z})
        if (ch < 0 || ch >= info.channel_count) __builtin_trap();
      all.push_back(static_cast<int>(b));
    }
    const std::size_t values = static_cast<std::size_t>(info.channel_count);
    std::vector<float> sample(values);
    RigidBodyPoses poses;
    for (std::size_t at = xml.size(); at + 4 * values <= input.size(); at += 4 * values) {
      std::memcpy(sample.data(), input.data() + at, 4 * values);
      decode_rigid_bodies(layout, all, sample, poses, origin);
      for (std::size_t m = 0; m < all.size(); ++m) {
        const Eigen::Vector3d& p = poses.position_m[m];
        if (std::isnan(p.x()) != std::isnan(p.y()) || std::isnan(p.x()) != std::isnan(p.z())) __builtin_trap();
        if (!std::isnan(p.x()))
          for (int k = 0; k < 3; ++k)
            if (!metrack::in_range(metrack::range::kPositionM, p[k])) __builtin_trap();
        const Eigen::Quaterniond& q = poses.orientation[m];
        if (!std::isnan(q.w()) && std::abs(q.norm() - 1.0) > 1e-9) __builtin_trap();
      }
    }
  } catch (const metrack::Error& e) {
    metrack::fuzz::check_lsl_error(e, origin);
  }
  return 0;
}
