#pragma once
// Deterministic random numbers for the simulator: xoshiro256** seeded through
// splitmix64 (Blackman & Vigna, 2018). Written out here
// rather than taken from <random> because std::normal_distribution's output is
// implementation-defined: a seed must give the same recording everywhere.
// Gaussian by Marsaglia and Tsang's ziggurat (J. Stat. Softw. 5(8), 2000),
// 128 layers: exact Gaussian, about a fifth of the cost of the polar method
// (the simulator draws some 30 normals per sample).
#include <cstdint>

namespace metrack::sim {

class Rng {
 public:
  explicit Rng(std::uint64_t seed);
  // A child stream, independent for practical purposes (seeded by name).
  Rng fork(std::uint64_t stream) const;

  std::uint64_t next();
  double uniform();                       // [0, 1)
  double uniform(double lo, double hi);   // [lo, hi)
  double normal();                        // N(0, 1)
  double normal(double mean, double sigma) { return mean + sigma * normal(); }

 private:
  std::uint64_t s_[4];
  double normal_tail(std::int32_t hz, int iz);
};

}  // namespace metrack::sim
