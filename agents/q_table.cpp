#include "agents/q_table.hpp"

#include "bus/random.hpp"

namespace pursuit::agents {

void QTable::randomize(uint64_t seed, int32_t robot_id, double scale) {
  bus::Rng rng = bus::Rng::split(seed, bus::Stream::kQInit, {robot_key(robot_id)});
  for (double& q : values_) q = rng.uniform(-scale, scale);
}

}  // namespace pursuit::agents
