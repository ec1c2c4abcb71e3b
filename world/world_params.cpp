#include "world/world_params.hpp"

#include <cmath>
#include <cstdio>

namespace pursuit::world {
namespace {

// A number as the config would show it ("40", "0.5236").
std::string num(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", x);
  return buf;
}

std::string key(const char* name) { return std::string("world.") + name; }

// "" if `value` is finite and within [lo, hi], else the message naming the key.
std::string in_range(const char* name, double value, double lo, double hi) {
  if (!std::isfinite(value)) return key(name) + " (" + num(value) + ") must be a finite number";
  if (value < lo || value > hi) {
    return key(name) + " (" + num(value) + ") must be within [" + num(lo) + ", " + num(hi) + "]";
  }
  return "";
}

}  // namespace

std::string WorldParams::check() const {
  struct Ranged {
    const char* name;
    double value;
    double lo;
    double hi;
  };
  const Ranged ranged[] = {
      {"arena_width", arena_width, 1.0, 1e6},
      {"arena_height", arena_height, 1.0, 1e6},
      {"chasers", static_cast<double>(chasers), 1.0, static_cast<double>(bus::kMaxChasers)},
      {"robot_radius", robot_radius, 0.1, 1e5},
      {"chaser_speed", chaser_speed, 0.0, 1e5},
      {"escapee_speed", escapee_speed, 0.0, 1e5},
      {"chaser_turn_step", chaser_turn_step, 0.0, bus::kPi},
      {"chaser_backward_speed", chaser_backward_speed, 0.0, 1e5},
      {"escapee_max_turn", escapee_max_turn, 0.0, bus::kPi},
      {"escapee_backward_speed", escapee_backward_speed, 0.0, 1e5},
      {"far_range", far_range, 0.0, 1e6},
      {"far_half_angle", far_half_angle, 0.0, bus::kPi},
      {"near_range", near_range, 0.0, 1e6},
      {"capture_distance", capture_distance, 0.0, 1e6},
      {"max_cycles", static_cast<double>(max_cycles), 1.0, 1e7},
      {"min_start_separation", min_start_separation, 0.0, 1e6},
  };
  for (const Ranged& r : ranged) {
    std::string err = in_range(r.name, r.value, r.lo, r.hi);
    if (!err.empty()) return err;
  }
  const double diameter = 2.0 * robot_radius;
  if (arena_width < diameter || arena_height < diameter) {
    return key("arena_width") + " x " + key("arena_height") + " (" + num(arena_width) + " x " +
           num(arena_height) + ") must hold a robot of " + key("robot_radius") + " (" +
           num(robot_radius) + ")";
  }
  if (far_range < near_range) {
    return key("far_range") + " (" + num(far_range) + ") must be >= " + key("near_range") + " (" +
           num(near_range) + ")";
  }
  if (capture_distance < diameter) {
    return key("capture_distance") + " (" + num(capture_distance) + ") must be >= 2 * " +
           key("robot_radius") + " (" + num(diameter) + "): robots never overlap, so no capture";
  }
  if (min_start_separation <= capture_distance) {
    return key("min_start_separation") + " (" + num(min_start_separation) + ") must be > " +
           key("capture_distance") + " (" + num(capture_distance) +
           "), else a round could start captured";
  }
  if (min_start_separation > std::hypot(arena_width, arena_height) - diameter) {
    return key("min_start_separation") + " (" + num(min_start_separation) +
           ") does not fit in the arena";
  }
  if (obstacles.size() > kMaxObstacles) {
    return key("obstacles") + " (" + std::to_string(obstacles.size()) + " of them) must be at most " +
           std::to_string(kMaxObstacles);
  }
  for (std::size_t i = 0; i < obstacles.size(); ++i) {
    const bus::Rect& o = obstacles[i];
    const std::string name = key("obstacles") + "[" + std::to_string(i) + "]";
    if (!std::isfinite(o.x) || !std::isfinite(o.y) || !std::isfinite(o.width) ||
        !std::isfinite(o.height)) {
      return name + " must have finite x, y, width, height";
    }
    if (o.width <= 0.0 || o.height <= 0.0) {
      return name + " (" + num(o.width) + " x " + num(o.height) + ") must have width, height > 0";
    }
    if (o.x < 0.0 || o.y < 0.0 || o.x + o.width > arena_width || o.y + o.height > arena_height) {
      return name + " (" + num(o.x) + ", " + num(o.y) + ", " + num(o.width) + ", " +
             num(o.height) + ") must lie inside the arena (" + num(arena_width) + " x " +
             num(arena_height) + ")";
    }
  }
  return "";
}

}  // namespace pursuit::world
