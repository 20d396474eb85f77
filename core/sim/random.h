#pragma once
// Deterministic random numbers for the simulator: xoshiro256** seeded through
// splitmix64 (Blackman & Vigna, 2018), Gaussian by Box-Muller. Written out here
// rather than taken from <random> because std::normal_distribution's output is
// implementation-defined: a seed must give the same recording everywhere.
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
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace metrack::sim
