#include "world/world_state.hpp"

#include <cstring>

namespace pursuit::world {

uint64_t state_hash(const WorldState& state) {
  // FNV-1a's prime applied a 64-bit word at a time (byte-wise FNV was an eighth of a whole
  // in-process cycle), then a splitmix64 finaliser so every input bit reaches every output bit.
  constexpr uint64_t kPrime = 0x100000001b3ULL;
  uint64_t h = 0xcbf29ce484222325ULL;
  auto mix = [&h](uint64_t word) {
    h ^= word;
    h *= kPrime;
    h ^= h >> 29;
  };
  auto bits = [](double x) {
    uint64_t u = 0;
    std::memcpy(&u, &x, sizeof u);
    return u;
  };
  mix(state.round);
  mix(state.cycle);
  mix(static_cast<uint64_t>(state.robot_count));
  for (int i = 0; i < state.robot_count; ++i) {
    const bus::Pose& p = state.robots[i].pose;
    mix(bits(p.x));
    mix(bits(p.y));
    mix(bits(p.heading));
  }
  h ^= h >> 30;
  h *= 0xbf58476d1ce4e5b9ULL;
  h ^= h >> 27;
  h *= 0x94d049bb133111ebULL;
  return h ^ (h >> 31);
}

}  // namespace pursuit::world
