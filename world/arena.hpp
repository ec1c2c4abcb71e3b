#pragma once
// Geometry of the arena: which circles are free, how far a circle can travel before it touches
// something, line of sight, the nearest wall. Free functions over WorldParams and WorldState.

#include "bus/geometry.hpp"
#include "world/world_params.hpp"
#include "world/world_state.hpp"

namespace pursuit::world {

/// Gap (surface to surface) at or below which two things count as touching.
constexpr double kTouchGap = 0.01;

/// Distance from `p` to the closest point of rectangle `r` (0 inside).
double distance_to_rect(const bus::Point& p, const bus::Rect& r);

/// True if a robot centred at `p` lies inside the arena, outside every obstacle and apart from
/// every other robot (robot `self` is skipped; centres at least two radii apart). Touching is free.
bool circle_free(const WorldParams& params, const WorldState& state, int self, const bus::Point& p);

/// The fraction in [0, 1] of displacement (dx, dy) that robot `self` can travel from its position
/// before it would overlap a wall, an obstacle or another robot. The end point is always free.
double free_fraction(const WorldParams& params, const WorldState& state, int self, double dx,
                     double dy);

/// True if nothing (no obstacle interior) blocks the segment between `a` and `b`.
bool line_of_sight(const WorldParams& params, const bus::Point& a, const bus::Point& b);

/// The nearest point of any wall or obstacle boundary to a centre `p`, and its distance.
struct NearestWall {
  bus::Point point;
  double distance = 0.0;
  double direction = 0.0;  // global direction from the centre to `point`
};
/// Nearest wall or obstacle boundary point to `p` (ties: left, right, bottom, top, then obstacles).
NearestWall nearest_wall(const WorldParams& params, const bus::Point& p);

/// Free distance from `p` along the unit vector (c, s) to the first wall or obstacle (centre to
/// boundary).
double ray_to_wall(const WorldParams& params, const bus::Point& p, double c, double s);

}  // namespace pursuit::world
