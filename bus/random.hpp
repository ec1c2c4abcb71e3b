#pragma once
// Seeded random streams, split by key (like Madrona's rand::split_i): every entity and round draws
// from its own stream, so adding a robot or skipping a round never shifts another's numbers.
// No global state, no wall clock: the caller seeds every generator.

#include <cstdint>
#include <initializer_list>

#include "bus/faults.hpp"

namespace pursuit::bus {

/// Named stream keys, so that two modules never split the same stream by accident.
enum class Stream : uint64_t {
  kStartPositions = 1,   // world: start poses of training rounds, key (round)
  kEvalPositions = 2,    // world: start poses of evaluation rounds, key (checkpoint, index)
  kQInit = 3,            // chaser: Q-table initial values, key (robot id)
  kExploration = 4,      // chaser: action selection, key (robot id, round)
  kEscapeeRandom = 5,    // escapee: random motion, key (round)
  kFaults = 6,           // fault seed derivation
};

/// xoshiro256** generator; small, fast, and identical on every platform.
class Rng {
 public:
  /// A generator seeded from one 64-bit seed (expanded with splitmix64).
  explicit Rng(uint64_t seed = 0) {
    uint64_t x = seed;
    for (uint64_t& w : s_) {
      x += 0x9e3779b97f4a7c15ULL;
      w = mix64(x);
    }
  }
  /// The stream for (seed, stream, keys...): independent of every other key.
  static Rng split(uint64_t seed, Stream stream, std::initializer_list<uint64_t> keys = {}) {
    uint64_t h = mix64(seed ^ mix64(static_cast<uint64_t>(stream)));
    for (uint64_t k : keys) h = mix64(h ^ mix64(k + 0x632be59bd9b4e019ULL));
    return Rng(h);
  }
  /// 64 random bits.
  uint64_t next() {
    const uint64_t result = rotl(s_[1] * 5, 7) * 9;
    const uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }
  /// Uniform in [0, 1).
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  /// Uniform in [lo, hi).
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  /// Uniform integer in [0, n), n > 0 (Lemire's multiply-shift; bias below 2^-32 for small n).
  uint32_t below(uint32_t n) {
    return static_cast<uint32_t>(((next() >> 32) * static_cast<uint64_t>(n)) >> 32);
  }

 private:
  static uint64_t rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  uint64_t s_[4];
};

}  // namespace pursuit::bus
