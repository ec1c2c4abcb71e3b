#include "tests/support/world_scenarios.hpp"

namespace pursuit::world::testing {

WorldState make_state(std::initializer_list<bus::Pose> poses) {
  WorldState s;
  s.round = 1;
  s.cycle = 0;
  int slot = 0;
  for (const bus::Pose& p : poses) {
    RobotTruth& r = s.robots[slot];
    r.id = id_of(slot);
    r.role = slot == 0 ? bus::Role::kEscapee : bus::Role::kChaser;
    r.pose = p;
    slot++;
  }
  s.robot_count = slot;
  return s;
}

WorldParams params_with(int chasers) {
  WorldParams p;
  p.chasers = chasers;
  return p;
}

Moves all(bus::Move move) {
  Moves m{};
  for (RobotMove& r : m) r.move = move;
  return m;
}

}  // namespace pursuit::world::testing
