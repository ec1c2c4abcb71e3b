#include <gtest/gtest.h>

#include <cstdio>
#include <ctime>

#include "bus/random.hpp"
#include "world/world.hpp"

namespace pursuit::world {
namespace {

// 10,000 cycles of seeded random moves over rounds that restart on capture or max_cycles; returns
// the hash of every cycle's state folded together.
uint64_t run_cycles(const WorldParams& p, uint64_t seed, int cycles) {
  WorldState s;
  uint32_t round = 1;
  if (!start_round(p, s, round, training_start_rng(seed, round))) return 0;
  bus::Rng rng(seed);
  uint64_t folded = 0;
  bus::Observation obs;
  for (int t = 0; t < cycles; ++t) {
    for (int i = 0; i < s.robot_count; ++i) build_observation(p, s, i, {}, &obs);
    Moves moves{};
    for (int i = 0; i < s.robot_count; ++i) {
      moves[i].move = static_cast<bus::Move>(rng.below(bus::kMoveCount));
      moves[i].turn = rng.uniform(-1.0, 1.0);
    }
    const StepEvents ev = step(p, s, moves);
    folded = bus::mix64(folded ^ state_hash(s));
    if (ev.round_over) {
      round++;
      if (!start_round(p, s, round, training_start_rng(seed, round))) return 0;
    }
  }
  return folded;
}

WorldParams hash_params() {
  WorldParams p;
  p.max_cycles = 300;
  p.obstacles = {{250, 250, 100, 100}};
  return p;
}

TEST(DeterminismTest, TenThousandCyclesGiveTheKnownHash) {
  const uint64_t h = run_cycles(hash_params(), 20240601, 10000);
  // The one value: a change here means the world's physics or sampling changed (on purpose or not).
  EXPECT_EQ(h, 0x3e9a9c48de422f33ull) << std::hex << "0x" << h;
}

TEST(DeterminismTest, SameSeedSameHashDifferentSeedDifferentHash) {
  const WorldParams p = hash_params();
  EXPECT_EQ(run_cycles(p, 1, 2000), run_cycles(p, 1, 2000));
  EXPECT_NE(run_cycles(p, 1, 2000), run_cycles(p, 2, 2000));
}

}  // namespace
}  // namespace pursuit::world
