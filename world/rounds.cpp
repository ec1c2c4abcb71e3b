#include "world/rounds.hpp"

#include <sstream>

#include "bus/geometry.hpp"
#include "world/arena.hpp"

namespace pursuit::world {
namespace {

// Draws per robot before a placement is given up; generous, since a failure ends the run.
constexpr int kPlacementDraws = 10000;

// True if a robot at `p` keeps kStartClearance from walls, obstacles and robots in slots < slot.
bool clear_start(const WorldParams& params, const WorldState& state, int slot, const bus::Point& p) {
  const double reach = params.robot_radius + kStartClearance;
  for (const bus::Rect& o : params.obstacles) {
    if (distance_to_rect(p, o) < reach) return false;
  }
  for (int j = 0; j < slot; ++j) {
    const double d = bus::distance(p, bus::position(state.robots[j].pose));
    if (d < 2.0 * params.robot_radius + kStartClearance) return false;
    if (j == 0 && d < params.min_start_separation) return false;
  }
  return true;
}

}  // namespace

bool start_round(const WorldParams& params, WorldState& state, uint32_t round, bus::Rng rng) {
  state = WorldState{};
  state.round = round;
  state.robot_count = params.robot_count();
  const double reach = params.robot_radius + kStartClearance;
  const double x_lo = reach;
  const double x_hi = params.arena_width - reach;
  const double y_lo = reach;
  const double y_hi = params.arena_height - reach;
  if (x_hi < x_lo || y_hi < y_lo) return false;
  for (int slot = 0; slot < state.robot_count; ++slot) {
    RobotTruth& robot = state.robots[slot];
    robot.id = id_of(slot);
    robot.role = slot == 0 ? bus::Role::kEscapee : bus::Role::kChaser;
    bool placed = false;
    for (int draw = 0; draw < kPlacementDraws && !placed; ++draw) {
      const bus::Point p{rng.uniform(x_lo, x_hi), rng.uniform(y_lo, y_hi)};
      if (!clear_start(params, state, slot, p)) continue;
      robot.pose = {p.x, p.y, bus::wrap_angle(rng.uniform(-bus::kPi, bus::kPi))};
      placed = true;
    }
    if (!placed) return false;
  }
  return true;
}

std::string no_room_text(const WorldParams& params) {
  std::ostringstream out;
  out << "no valid start positions: world.chasers (" << params.chasers << ") robots and the escapee of "
      << "world.robot_radius (" << params.robot_radius << ") do not fit in the " << params.arena_width << " x "
      << params.arena_height << " arena with world.min_start_separation (" << params.min_start_separation << ")";
  if (!params.obstacles.empty()) out << " and world.obstacles (" << params.obstacles.size() << ")";
  return out.str();
}

}  // namespace pursuit::world
