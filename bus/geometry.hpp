#pragma once
// Angle and frame math shared by the world and the agents. It is written once, here, beside the
// message structs whose frames it defines: global frame x right, y up, headings CCW from +x; a
// robot's own frame is polar, angle 0 along its heading, CCW positive (the paper's Section II).

#include <cmath>

#include "bus/messages.hpp"
#include "bus/portable_math.hpp"

namespace pursuit::bus {

using pmath::kPi;  // the double nearest pi, defined once
constexpr double kTwoPi = 2.0 * kPi;

/// Wraps an angle into (-pi, pi].
inline double wrap_angle(double a) {
  // fmod returns a itself when |a| < 2 pi (the common case): skip the call, not the result.
  if (!(std::fabs(a) < kTwoPi)) a = std::fmod(a, kTwoPi);
  if (a <= -kPi) a += kTwoPi;
  if (a > kPi) a -= kTwoPi;
  return a;
}

/// Degrees to radians.
constexpr double deg(double degrees) { return degrees * kPi / 180.0; }

/// A point in global coordinates.
struct Point {
  double x = 0.0;
  double y = 0.0;
};

/// Relative polar coordinates (distance, angle) of `target` seen from `from`, in from's frame.
struct Polar {
  double distance = 0.0;
  double angle = 0.0;
};

/// Where `target` is in the frame of a robot at `from`.
inline Polar to_polar(const Pose& from, const Point& target) {
  const double dx = target.x - from.x;
  const double dy = target.y - from.y;
  return {std::sqrt(dx * dx + dy * dy), wrap_angle(pmath::atan2(dy, dx) - from.heading)};
}

/// The global point at (distance, angle) in the frame of a robot at `from`.
inline Point from_polar(const Pose& from, const Polar& rel) {
  const pmath::SinCos a = pmath::sin_cos(from.heading + rel.angle);
  return {from.x + rel.distance * a.cos, from.y + rel.distance * a.sin};
}

/// Euclidean distance between two points.
inline double distance(const Point& a, const Point& b) {
  const double dx = a.x - b.x;
  const double dy = a.y - b.y;
  return std::sqrt(dx * dx + dy * dy);
}

/// A pose's position as a point.
inline Point position(const Pose& p) { return {p.x, p.y}; }

}  // namespace pursuit::bus
