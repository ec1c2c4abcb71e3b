#pragma once
// One decision cycle of physics: kinematics of the paper's Simple Action Set, collision
// resolution, contacts and capture. `step` takes constant params and changing state and returns
// this step's events (MuJoCo's mj_step, Box2D's event arrays).

#include <cstdint>

#include "world/world_params.hpp"
#include "world/world_state.hpp"

namespace pursuit::world {

/// Where one move would take a robot if nothing were in the way.
struct Motion {
  double heading = 0.0;  // new heading, wrapped into (-pi, pi]
  double dx = 0.0;       // intended displacement this cycle
  double dy = 0.0;
  double direction = 1.0;  // +1 for forward motion, -1 for the backward moves (sign of speed)
  double heading_cos = 1.0;  // unit vector of the new heading
  double heading_sin = 0.0;
};

/// The intended motion of `robot` under `move` (turns first, then translation; see notes).
Motion kinematics(const WorldParams& params, const RobotTruth& robot, const RobotMove& move);

/// What happened in one step.
struct StepEvents {
  bool round_over = false;  // capture, or the round's max_cycles reached
  bool captured = false;
  int32_t captor = 0;       // with captured: the nearest capturing chaser (ties: lowest id)
  uint32_t cycles = 0;      // cycles stepped in this round, this one included
  uint32_t blocked = 0;     // bit per slot: the robot's motion was cut short by a contact
};

/// Contact state change from last cycle's touching flag to this cycle's.
bus::Contact contact_change(bool was_touching, bool touching);

/// True if a robot centred at `p` touches (within kTouchGap) a wall or an obstacle.
bool touches_wall(const WorldParams& params, const bus::Point& p);

/// Advances the world one decision cycle with one move per robot slot. Robots move in slot order
/// (escapee, then chasers by id), each clipped along its path against everything in its way, so
/// no robot ever leaves the arena, enters an obstacle or overlaps another. A state whose round is
/// over is not stepped (the events repeat the outcome).
StepEvents step(const WorldParams& params, WorldState& state, const Moves& moves);

}  // namespace pursuit::world
