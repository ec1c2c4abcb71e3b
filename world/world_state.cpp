#include "world/world_state.hpp"

#include <cstring>

namespace pursuit::world {

uint64_t state_hash(const WorldState& state) {
  constexpr uint64_t kPrime = 0x100000001b3ULL;
  uint64_t h = 0xcbf29ce484222325ULL;
  auto mix = [&h](uint64_t word) {
    for (int b = 0; b < 8; ++b) {
      h ^= (word >> (8 * b)) & 0xffu;
      h *= kPrime;
    }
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
  return h;
}

}  // namespace pursuit::world
