#include "bus/sample_checks.hpp"

#include <algorithm>
#include <cmath>

namespace pursuit::bus {
namespace {

// Headings and relative angles are wrapped to (-pi, pi] by their writers; a little slack for rounding.
constexpr double kMaxAngle = 7.0;

bool finite(double v) { return std::isfinite(v); }
bool finite(const Pose& p) { return finite(p.x) && finite(p.y) && finite(p.heading); }

// A distance or speed no robot in this arena can have: twice its diagonal with margins (generous,
// so that no rounding and no scripted test world is near it; a lie of 5e10 is far beyond).
double max_distance(const ArenaBounds& a) {
  return 2.0 * (std::hypot(a.width, a.height) + 2.0 * a.margin());
}

bool angle_ok(double a) { return std::fabs(a) <= kMaxAngle; }

}  // namespace

double ArenaBounds::margin() const { return 0.1 * std::max(width, height); }

bool ArenaBounds::contains(double x, double y) const {
  const double m = margin();
  return x >= -m && x <= width + m && y >= -m && y <= height + m;
}

std::optional<Reject> check_content(const Observation& obs, const ArenaBounds& arena) {
  if (obs.round == 0 || obs.percept_count > kMaxPercepts ||
      static_cast<uint8_t>(obs.wall_contact) > static_cast<uint8_t>(Contact::kFreed) ||
      static_cast<uint8_t>(obs.teammate_contact) > static_cast<uint8_t>(Contact::kFreed) ||
      obs.escapee_strategy > static_cast<uint8_t>(EscapeeStrategy::kHuman)) {
    return Reject::kOutOfRange;
  }
  if (!finite(obs.pose) || !finite(obs.speed) || !finite(obs.wall_distance) || !finite(obs.wall_angle) ||
      !finite(obs.wall_ahead)) {
    return Reject::kNotFinite;
  }
  const double far = max_distance(arena);
  if (!arena.contains(obs.pose.x, obs.pose.y) || !angle_ok(obs.pose.heading) || std::fabs(obs.speed) > far ||
      std::fabs(obs.wall_distance) > far || !angle_ok(obs.wall_angle) || std::fabs(obs.wall_ahead) > far) {
    return Reject::kOutOfRange;
  }
  for (int i = 0; i < obs.percept_count; ++i) {
    const Percept& p = obs.percepts[i];
    if (!finite(p.distance) || !finite(p.angle)) return Reject::kNotFinite;
    if (static_cast<uint8_t>(p.role) > static_cast<uint8_t>(Role::kEscapee) ||
        (p.fields & ~(kFarField | kNearField)) != 0 || p.distance < 0.0 || p.distance > far ||
        !angle_ok(p.angle)) {
      return Reject::kOutOfRange;
    }
  }
  return std::nullopt;
}

std::optional<Reject> check_content(const TeamReport& r, const ArenaBounds& arena) {
  if (r.round == 0) return Reject::kOutOfRange;
  if (!finite(r.pose) || !finite(r.speed) ||
      (r.escapee_seen && (!finite(r.escapee_distance) || !finite(r.escapee_angle)))) {
    return Reject::kNotFinite;
  }
  const double far = max_distance(arena);
  if (!arena.contains(r.pose.x, r.pose.y) || !angle_ok(r.pose.heading) || std::fabs(r.speed) > far ||
      (r.escapee_seen && (r.escapee_distance < 0.0 || r.escapee_distance > far || !angle_ok(r.escapee_angle)))) {
    return Reject::kOutOfRange;
  }
  return std::nullopt;
}

}  // namespace pursuit::bus
