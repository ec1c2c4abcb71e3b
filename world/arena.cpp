#include "world/arena.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "bus/portable_math.hpp"

namespace pursuit::world {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Squared distance from p to the closest point of r (0 inside).
double squared_distance_to_rect(const bus::Point& p, const bus::Rect& r) {
  const double dx = std::max({r.x - p.x, 0.0, p.x - (r.x + r.width)});
  const double dy = std::max({r.y - p.y, 0.0, p.y - (r.y + r.height)});
  return dx * dx + dy * dy;
}

// First t >= 0 at which p + t d comes closer than `radius` to q; kInf if never. A point already
// touching or overlapping blocks only motion that goes further in.
double circle_toi(const bus::Point& p, double dx, double dy, const bus::Point& q, double radius) {
  const double mx = p.x - q.x;
  const double my = p.y - q.y;
  const double b = mx * dx + my * dy;  // half of the quadratic's b
  if (b >= 0.0) return kInf;           // moving away or tangentially
  const double c = mx * mx + my * my - radius * radius;
  if (c <= 0.0) return 0.0;
  const double a = dx * dx + dy * dy;
  const double disc = b * b - a * c;
  if (disc < 0.0) return kInf;
  return (-b - std::sqrt(disc)) / a;
}

// First t >= 0 at which p + t d enters the open box [x0, x1] x [y0, y1]; kInf if never. Sliding
// along a face is not entering.
double box_toi(const bus::Point& p, double dx, double dy, double x0, double x1, double y0,
               double y1) {
  double tmin = -kInf;
  double tmax = kInf;
  const double origin[2] = {p.x, p.y};
  const double dir[2] = {dx, dy};
  const double lo[2] = {x0, y0};
  const double hi[2] = {x1, y1};
  for (int axis = 0; axis < 2; ++axis) {
    if (dir[axis] == 0.0) {
      if (origin[axis] <= lo[axis] || origin[axis] >= hi[axis]) return kInf;
      continue;
    }
    double t1 = (lo[axis] - origin[axis]) / dir[axis];
    double t2 = (hi[axis] - origin[axis]) / dir[axis];
    if (t1 > t2) std::swap(t1, t2);
    tmin = std::max(tmin, t1);
    tmax = std::min(tmax, t2);
  }
  if (tmin >= tmax || tmax <= 0.0) return kInf;
  return std::max(tmin, 0.0);
}

// Time of impact of a circle of `radius` against a rectangle: the ray against the rectangle's
// Minkowski sum with the circle (two boxes and four corner circles).
double rect_toi(const bus::Point& p, double dx, double dy, const bus::Rect& r, double radius) {
  const double x1 = r.x + r.width;
  const double y1 = r.y + r.height;
  double t = box_toi(p, dx, dy, r.x - radius, x1 + radius, r.y, y1);
  t = std::min(t, box_toi(p, dx, dy, r.x, x1, r.y - radius, y1 + radius));
  t = std::min(t, circle_toi(p, dx, dy, {r.x, r.y}, radius));
  t = std::min(t, circle_toi(p, dx, dy, {x1, r.y}, radius));
  t = std::min(t, circle_toi(p, dx, dy, {r.x, y1}, radius));
  t = std::min(t, circle_toi(p, dx, dy, {x1, y1}, radius));
  return t;
}

}  // namespace

double distance_to_rect(const bus::Point& p, const bus::Rect& r) {
  return std::sqrt(squared_distance_to_rect(p, r));
}

bool circle_free(const WorldParams& params, const WorldState& state, int self, const bus::Point& p) {
  const double r = params.robot_radius;
  if (!(p.x >= r && p.x <= params.arena_width - r && p.y >= r && p.y <= params.arena_height - r)) {
    return false;  // also rejects NaN
  }
  const double r2 = r * r;
  for (const bus::Rect& o : params.obstacles) {
    if (squared_distance_to_rect(p, o) < r2) return false;
  }
  const double d2 = 4.0 * r2;
  for (int j = 0; j < state.robot_count; ++j) {
    if (j == self) continue;
    const double dx = state.robots[j].pose.x - p.x;
    const double dy = state.robots[j].pose.y - p.y;
    if (dx * dx + dy * dy < d2) return false;
  }
  return true;
}

double free_fraction(const WorldParams& params, const WorldState& state, int self, double dx,
                     double dy) {
  if (dx == 0.0 && dy == 0.0) return 1.0;
  if (!std::isfinite(dx) || !std::isfinite(dy)) return 0.0;
  const bus::Point p = bus::position(state.robots[self].pose);
  const double r = params.robot_radius;
  double t = 1.0;
  if (dx > 0.0) t = std::min(t, (params.arena_width - r - p.x) / dx);
  if (dx < 0.0) t = std::min(t, (r - p.x) / dx);
  if (dy > 0.0) t = std::min(t, (params.arena_height - r - p.y) / dy);
  if (dy < 0.0) t = std::min(t, (r - p.y) / dy);
  for (const bus::Rect& o : params.obstacles) t = std::min(t, rect_toi(p, dx, dy, o, r));
  for (int j = 0; j < state.robot_count; ++j) {
    if (j == self) continue;
    t = std::min(t, circle_toi(p, dx, dy, bus::position(state.robots[j].pose), 2.0 * r));
  }
  // The analytic contact point can land a rounding error inside; back off until it is free.
  const double length = std::sqrt(dx * dx + dy * dy);
  double backoff = 1e-9;
  for (int attempt = 0; attempt < 8 && t > 0.0; ++attempt) {
    if (circle_free(params, state, self, {p.x + t * dx, p.y + t * dy})) return t;
    t -= backoff / length;
    backoff *= 16.0;
  }
  return 0.0;
}

bool line_of_sight(const WorldParams& params, const bus::Point& a, const bus::Point& b) {
  const double dx = b.x - a.x;
  const double dy = b.y - a.y;
  for (const bus::Rect& o : params.obstacles) {
    double tmin = 0.0;
    double tmax = 1.0;
    const double origin[2] = {a.x, a.y};
    const double dir[2] = {dx, dy};
    const double lo[2] = {o.x, o.y};
    const double hi[2] = {o.x + o.width, o.y + o.height};
    bool misses = false;
    for (int axis = 0; axis < 2 && !misses; ++axis) {
      if (dir[axis] == 0.0) {
        misses = origin[axis] <= lo[axis] || origin[axis] >= hi[axis];
        continue;
      }
      double t1 = (lo[axis] - origin[axis]) / dir[axis];
      double t2 = (hi[axis] - origin[axis]) / dir[axis];
      if (t1 > t2) std::swap(t1, t2);
      tmin = std::max(tmin, t1);
      tmax = std::min(tmax, t2);
    }
    // Only a segment through the interior blocks; grazing an edge or a corner does not.
    if (!misses && tmin < tmax) return false;
  }
  return true;
}

NearestWall nearest_wall(const WorldParams& params, const bus::Point& p) {
  // Walls are axis-aligned, so their directions are known without atan2.
  NearestWall best{{0.0, p.y}, p.x, bus::kPi};
  auto consider = [&best](const bus::Point& q, double d, double direction) {
    if (d < best.distance) best = NearestWall{q, d, direction};
  };
  consider({params.arena_width, p.y}, params.arena_width - p.x, 0.0);
  consider({p.x, 0.0}, p.y, -bus::kPi / 2);
  consider({p.x, params.arena_height}, params.arena_height - p.y, bus::kPi / 2);
  int nearest_obstacle = -1;
  double best2 = best.distance * best.distance;
  for (std::size_t i = 0; i < params.obstacles.size(); ++i) {
    const double d2 = squared_distance_to_rect(p, params.obstacles[i]);
    if (d2 < best2) {
      best2 = d2;
      nearest_obstacle = static_cast<int>(i);
    }
  }
  if (nearest_obstacle >= 0) {
    const bus::Rect& o = params.obstacles[nearest_obstacle];
    const bus::Point q{std::clamp(p.x, o.x, o.x + o.width), std::clamp(p.y, o.y, o.y + o.height)};
    best = NearestWall{q, std::sqrt(best2), bus::pmath::atan2(q.y - p.y, q.x - p.x)};
  }
  return best;
}

double ray_to_wall(const WorldParams& params, const bus::Point& p, double c, double s) {
  double t = kInf;
  if (c > 0.0) t = std::min(t, (params.arena_width - p.x) / c);
  if (c < 0.0) t = std::min(t, -p.x / c);
  if (s > 0.0) t = std::min(t, (params.arena_height - p.y) / s);
  if (s < 0.0) t = std::min(t, -p.y / s);
  for (const bus::Rect& o : params.obstacles) {
    // Closed slabs: a ray that meets an obstacle's face or corner stops there.
    double tmin = 0.0;
    double tmax = kInf;
    const double origin[2] = {p.x, p.y};
    const double dir[2] = {c, s};
    const double lo[2] = {o.x, o.y};
    const double hi[2] = {o.x + o.width, o.y + o.height};
    bool misses = false;
    for (int axis = 0; axis < 2 && !misses; ++axis) {
      if (dir[axis] == 0.0) {
        misses = origin[axis] < lo[axis] || origin[axis] > hi[axis];
        continue;
      }
      double t1 = (lo[axis] - origin[axis]) / dir[axis];
      double t2 = (hi[axis] - origin[axis]) / dir[axis];
      if (t1 > t2) std::swap(t1, t2);
      tmin = std::max(tmin, t1);
      tmax = std::min(tmax, t2);
    }
    if (!misses && tmin <= tmax) t = std::min(t, tmin);
  }
  return std::max(t, 0.0);
}

}  // namespace pursuit::world
