#pragma once
// The world's changing state: the truth about every robot, the round and cycle. Plain, fixed-size
// (bus::kMaxRobots slots), so stepping never allocates. Slot 0 is the escapee, slot k chaser k.

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

#include "bus/messages.hpp"
#include "bus/portable_math.hpp"

namespace pursuit::world {

/// The slot of robot `id` (escapee -1 -> 0, chaser k -> k), or -1 if `id` is no robot of a world
/// with `chasers` chasers.
inline int slot_of(int32_t id, int chasers) {
  if (id == bus::kEscapeeId) return 0;
  if (id >= 1 && id <= chasers) return id;
  return -1;
}

/// The robot id in slot `slot`.
inline int32_t id_of(int slot) { return slot == 0 ? bus::kEscapeeId : slot; }

/// The truth about one robot.
struct RobotTruth {
  int32_t id = 0;
  bus::Role role = bus::Role::kChaser;
  bus::Pose pose;
  double speed = 0.0;  // signed distance moved last cycle: negative for the backward moves
  bool wall_touch = false;   // touching a wall or obstacle now
  bool mate_touch = false;   // touching a teammate now (for the escapee: any chaser)
  bool escapee_touch = false;  // chasers: touching the escapee now
  bus::Contact wall_contact = bus::Contact::kNone;
  bus::Contact teammate_contact = bus::Contact::kNone;
  // cos and sin of `trig_heading`, so that a heading that did not change costs no trig. Valid only
  // while trig_heading == pose.heading (NaN at first: never equal).
  double trig_heading = std::numeric_limits<double>::quiet_NaN();
  double heading_cos = 1.0;
  double heading_sin = 0.0;
};

/// The unit vector of `robot`'s heading, from its cache when that is valid.
inline void heading_vector(const RobotTruth& robot, double* c, double* s) {
  if (robot.trig_heading == robot.pose.heading) {
    *c = robot.heading_cos;
    *s = robot.heading_sin;
  } else {
    const bus::pmath::SinCos sc = bus::pmath::sin_cos(robot.pose.heading);
    *c = sc.cos;
    *s = sc.sin;
  }
}

/// The world's changing state (MuJoCo's mjData to WorldParams' mjModel).
struct WorldState {
  uint32_t round = 0;  // 1-based; 0 before the first round
  uint32_t cycle = 0;  // cycles stepped in this round
  int robot_count = 0;
  std::array<RobotTruth, bus::kMaxRobots> robots{};
  bool round_over = false;
  bool captured = false;
  int32_t captor = 0;
};

/// One robot's move for one cycle, as the world applies it.
struct RobotMove {
  bus::Move move = bus::Move::kStop;
  double turn = 0.0;  // radians, kSteer only
};

/// Moves of every robot for one cycle, by slot.
using Moves = std::array<RobotMove, bus::kMaxRobots>;

/// A hash of the bit patterns of every pose, the cycle and the round (FNV-style, word-wise, with
/// a final avalanche): equal states hash equal; one differing bit almost surely changes it.
uint64_t state_hash(const WorldState& state);

}  // namespace pursuit::world
