#include "agents/formation.hpp"

#include <cmath>

namespace pursuit::agents {

double formation_force(const bus::Point* chasers, int n, bus::Point escapee) {
  double sx = 0.0;
  double sy = 0.0;
  for (int i = 0; i < n; ++i) {
    const double dx = chasers[i].x - escapee.x;
    const double dy = chasers[i].y - escapee.y;
    const double d = std::hypot(dx, dy);
    // A chaser on top of the escapee pulls in no direction (and the round is about to end anyway).
    if (!(d > 0.0) || !std::isfinite(d)) continue;
    sx += dx / d;  // cos theta_i
    sy += dy / d;  // sin theta_i
  }
  return std::hypot(sx, sy);
}

double formation_reward(double delta_force) {
  if (std::isnan(delta_force)) return 0.0;
  // Written as -tanh(dF / 2), which is the same function without overflow of e^dF for large dF.
  return -std::tanh(0.5 * delta_force);
}

void FormationTracker::reset() {
  has_force_ = false;
  force_ = 0.0;
  n_ = 0;
  cycle_ = 0;
}

double FormationTracker::update(uint32_t cycle, const bus::Point* chasers, int n,
                                bool escapee_known, bus::Point escapee) {
  if (!escapee_known || n <= 0 || !std::isfinite(escapee.x) || !std::isfinite(escapee.y)) {
    has_force_ = false;
    return 0.0;
  }
  const double f = formation_force(chasers, n, escapee);
  const bool first = !has_force_ || n != n_ || cycle <= cycle_;
  const double delta = f - force_;
  has_force_ = true;
  force_ = f;
  n_ = n;
  cycle_ = cycle;
  return first ? 0.0 : formation_reward(delta);
}

}  // namespace pursuit::agents
