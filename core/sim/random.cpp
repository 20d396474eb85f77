#include "core/sim/random.h"

#include <cmath>

#include "core/units.h"

namespace metrack::sim {

namespace {
std::uint64_t splitmix64(std::uint64_t& x) {
  std::uint64_t z = (x += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}
std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
}  // namespace

Rng::Rng(std::uint64_t seed) {
  std::uint64_t x = seed;
  for (auto& s : s_) s = splitmix64(x);
}

Rng Rng::fork(std::uint64_t stream) const {
  std::uint64_t x = s_[0] ^ rotl(s_[1], 17) ^ (stream * 0xd1b54a32d192ed03ULL);
  return Rng(splitmix64(x));
}

std::uint64_t Rng::next() {
  const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
  const std::uint64_t t = s_[1] << 17;
  s_[2] ^= s_[0];
  s_[3] ^= s_[1];
  s_[1] ^= s_[2];
  s_[0] ^= s_[3];
  s_[2] ^= t;
  s_[3] = rotl(s_[3], 45);
  return result;
}

double Rng::uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }

double Rng::uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

namespace {
struct ZigguratTables {
  std::uint32_t kn[128];
  double wn[128], fn[128];
  ZigguratTables() {
    const double m1 = 2147483648.0;
    double dn = 3.442619855899, tn = dn;
    const double vn = 9.91256303526217e-3;
    const double q = vn / std::exp(-0.5 * dn * dn);
    kn[0] = static_cast<std::uint32_t>((dn / q) * m1);
    kn[1] = 0;
    wn[0] = q / m1;
    wn[127] = dn / m1;
    fn[0] = 1.0;
    fn[127] = std::exp(-0.5 * dn * dn);
    for (int i = 126; i >= 1; --i) {
      dn = std::sqrt(-2.0 * std::log(vn / dn + std::exp(-0.5 * dn * dn)));
      kn[i + 1] = static_cast<std::uint32_t>((dn / tn) * m1);
      tn = dn;
      fn[i] = std::exp(-0.5 * dn * dn);
      wn[i] = dn / m1;
    }
  }
};
const ZigguratTables& zig() {
  static const ZigguratTables t;
  return t;
}
constexpr double kZigguratR = 3.442620;
}  // namespace

double Rng::normal() {
  const ZigguratTables& z = zig();
  const auto hz = static_cast<std::int32_t>(static_cast<std::uint32_t>(next() >> 32));
  const int iz = hz & 127;
  const std::uint32_t mag = hz < 0 ? static_cast<std::uint32_t>(-static_cast<std::int64_t>(hz))
                                   : static_cast<std::uint32_t>(hz);
  if (mag < z.kn[iz]) return hz * z.wn[iz];
  return normal_tail(hz, iz);
}

double Rng::normal_tail(std::int32_t hz, int iz) {
  const ZigguratTables& z = zig();
  while (true) {
    const double x = hz * z.wn[iz];
    if (iz == 0) {  // the base strip: sample the tail beyond r exactly
      double tx, ty;
      do {
        double u1 = uniform();
        while (u1 <= 0.0) u1 = uniform();
        double u2 = uniform();
        while (u2 <= 0.0) u2 = uniform();
        tx = -std::log(u1) / kZigguratR;
        ty = -std::log(u2);
      } while (ty + ty < tx * tx);
      return hz > 0 ? kZigguratR + tx : -kZigguratR - tx;
    }
    if (z.fn[iz] + uniform() * (z.fn[iz - 1] - z.fn[iz]) < std::exp(-0.5 * x * x)) return x;
    hz = static_cast<std::int32_t>(static_cast<std::uint32_t>(next() >> 32));
    iz = hz & 127;
    const std::uint32_t mag = hz < 0 ? static_cast<std::uint32_t>(-static_cast<std::int64_t>(hz))
                                     : static_cast<std::uint32_t>(hz);
    if (mag < z.kn[iz]) return hz * z.wn[iz];
  }
}

}  // namespace metrack::sim
