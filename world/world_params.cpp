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

}  // namespace

std::string WorldParams::check() const {
  if (std::string err = bus::check_ranges(*this, "world"); !err.empty()) return err;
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
  if (min_start_separation > std::sqrt(arena_width * arena_width + arena_height * arena_height) - diameter) {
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
