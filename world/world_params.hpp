#pragma once
// The [world] section of an experiment: arena, robots, kinematics, sensing, capture and rounds.
// Follows bus/params.hpp: plain fields with defaults, `visit` lists key/help/range, `check` the
// cross-field rules. Angles are radians in the struct; the config writes them in radians too.

#include <cstdint>
#include <string>
#include <vector>

#include "bus/geometry.hpp"
#include "bus/messages.hpp"
#include "bus/params.hpp"

namespace pursuit::world {

/// Most obstacles a map may have (keeps a step's cost bounded).
constexpr std::size_t kMaxObstacles = 256;

/// Everything constant about the world during one experiment (Section II of the paper).
struct WorldParams {
  double arena_width = 600.0;
  double arena_height = 600.0;
  std::vector<bus::Rect> obstacles;  // axis-aligned, inside the arena
  int32_t chasers = 3;
  double robot_radius = 10.0;
  double chaser_speed = 5.0;            // units per cycle, half the escapee's (the paper)
  double escapee_speed = 10.0;          // units per cycle
  double chaser_turn_step = bus::deg(30.0);   // heading change of one turn action, rad
  double chaser_backward_speed = 2.5;   // backward and left/right-back, units per cycle
  double escapee_max_turn = bus::deg(45.0);   // the escapee's turn limit per cycle, rad
  double escapee_backward_speed = 5.0;  // when the escapee (e.g. a human) backs up
  double far_range = 200.0;             // the paper's number is missing; see docs/paper-notes.md
  double far_half_angle = bus::deg(45.0);
  double near_range = 50.0;
  double capture_distance = 25.0;       // sum of radii + 5
  uint32_t max_cycles = 500;            // the paper's N
  double min_start_separation = 100.0;  // escapee to every chaser at a round's start

  /// Lists every key for the config parser (bus/params.hpp convention).
  template <class V>
  void visit(V& v) {
    v("arena_width", arena_width, "arena width in units", 1.0, 1e6);
    v("arena_height", arena_height, "arena height in units", 1.0, 1e6);
    v("obstacles", obstacles, "axis-aligned obstacles {x, y, width, height}, lower-left corner");
    v("chasers", chasers, "number of chasers (ids 1..n)", 1, bus::kMaxChasers);
    v("robot_radius", robot_radius, "radius of every robot", 0.1, 1e5);
    v("chaser_speed", chaser_speed, "chaser forward speed, units per cycle", 0.0, 1e5);
    v("escapee_speed", escapee_speed, "escapee forward speed, units per cycle", 0.0, 1e5);
    v("chaser_turn_step", chaser_turn_step, "heading change of a chaser turn action, rad", 0.0,
      bus::kPi);
    v("chaser_backward_speed", chaser_backward_speed,
      "chaser speed backward and left/right-back, units per cycle", 0.0, 1e5);
    v("escapee_max_turn", escapee_max_turn, "escapee turn limit per cycle, rad", 0.0, bus::kPi);
    v("escapee_backward_speed", escapee_backward_speed,
      "escapee speed backward and left/right-back, units per cycle", 0.0, 1e5);
    v("far_range", far_range, "far field (fan) range, centre to centre", 0.0, 1e6);
    v("far_half_angle", far_half_angle, "far field half angle either side of the heading, rad",
      0.0, bus::kPi);
    v("near_range", near_range, "near field (circle) radius, centre to centre", 0.0, 1e6);
    v("capture_distance", capture_distance, "a chaser this close (centres) captures", 0.0, 1e6);
    v("max_cycles", max_cycles, "decision cycles per round (the paper's N)", 1u, 10'000'000u);
    v("min_start_separation", min_start_separation,
      "least start distance, escapee to each chaser", 0.0, 1e6);
  }

  /// Cross-field rules; "" if fine, else a one-line message naming the key(s).
  std::string check() const;

  /// Robots in the world: the escapee plus the chasers.
  int robot_count() const { return chasers + 1; }
};

}  // namespace pursuit::world
