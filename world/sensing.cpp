#include "world/sensing.hpp"

#include <algorithm>
#include <cmath>

#include "bus/geometry.hpp"
#include "world/arena.hpp"

namespace pursuit::world {
namespace {

// Field edges are inclusive up to a rounding error, so that "exactly at 45 degrees" or "exactly
// at range" means seen whatever the last bit of atan2 or sqrt says.
constexpr double kEdgeSlack = 1e-9;

uint8_t fields_of(const WorldParams& params, const bus::Pose& seer, const bus::Point& target,
                  const bus::Polar& rel) {
  uint8_t fields = 0;
  if (rel.distance <= params.near_range + kEdgeSlack) fields |= bus::kNearField;
  if (rel.distance <= params.far_range + kEdgeSlack &&
      std::fabs(rel.angle) <= params.far_half_angle + kEdgeSlack) {
    fields |= bus::kFarField;
  }
  if (fields != 0 && !params.obstacles.empty() &&
      !line_of_sight(params, bus::position(seer), target)) {
    return 0;
  }
  return fields;
}

}  // namespace

uint8_t seen_fields(const WorldParams& params, const bus::Pose& seer, const bus::Point& target) {
  return fields_of(params, seer, target, bus::to_polar(seer, target));
}

void sense(const WorldParams& params, const WorldState& state, int slot, bus::Observation* obs) {
  const bus::Pose& self = state.robots[slot].pose;
  const bus::Point here = bus::position(self);
  // Robots out of both ranges are skipped before the costly atan2.
  const double range = std::max(params.far_range, params.near_range) + kEdgeSlack;
  const double range2 = range * range;
  uint8_t count = 0;
  for (int j = 0; j < state.robot_count; ++j) {
    if (j == slot) continue;
    const RobotTruth& other = state.robots[j];
    const bus::Point there = bus::position(other.pose);
    const double dx = there.x - here.x;
    const double dy = there.y - here.y;
    if (dx * dx + dy * dy > range2) continue;
    const bus::Polar rel = bus::to_polar(self, there);
    const uint8_t fields = fields_of(params, self, there, rel);
    if (fields == 0) continue;
    bus::Percept& p = obs->percepts[count++];
    p.id = other.id;
    p.role = other.role;
    p.fields = fields;
    p.distance = rel.distance;
    p.angle = rel.angle;
  }
  obs->percept_count = count;
  const NearestWall wall = nearest_wall(params, here);
  obs->wall_distance = wall.distance;
  obs->wall_angle = wall.distance > 0.0 ? bus::wrap_angle(wall.direction - self.heading) : 0.0;
  double c = 1.0;
  double s = 0.0;
  heading_vector(state.robots[slot], &c, &s);
  obs->wall_ahead = ray_to_wall(params, here, c, s);
}

void build_observation(const WorldParams& params, const WorldState& state, int slot,
                       const ObservationContext& context, bus::Observation* obs) {
  const RobotTruth& robot = state.robots[slot];
  obs->experiment_id = context.experiment_id;
  obs->round = state.round;
  obs->cycle = state.cycle;
  obs->robot_id = robot.id;
  obs->pose = robot.pose;
  obs->speed = robot.speed;
  sense(params, state, slot, obs);
  obs->wall_contact = robot.wall_contact;
  obs->teammate_contact = robot.teammate_contact;
  obs->escapee_contact = robot.escapee_touch;
  obs->round_over = state.round_over;
  obs->captured = state.captured;
  obs->captor = state.round_over && state.captured ? state.captor : 0;
  obs->evaluation = context.evaluation;
  obs->escapee_strategy = context.escapee_strategy;
  obs->training_round = context.training_round;
  obs->eval_index = context.eval_index;
}

}  // namespace pursuit::world
