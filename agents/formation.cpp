#include "agents/formation.hpp"

#include <cmath>

#include "bus/portable_math.hpp"

namespace pursuit::agents {

namespace {

// The unit pull of a chaser at `p` on the escapee (cos theta, sin theta); false when it has no
// direction (on top of the escapee, or not finite).
bool pull(bus::Point p, bus::Point escapee, double* ux, double* uy) {
  const double dx = p.x - escapee.x;
  const double dy = p.y - escapee.y;
  const double d = std::sqrt(dx * dx + dy * dy);
  // A chaser on top of the escapee pulls in no direction (and the round is about to end anyway).
  if (!(d > 0.0) || !std::isfinite(d)) return false;
  *ux = dx / d;
  *uy = dy / d;
  return true;
}

// The unit pulls of n chasers, summed in their order.
struct Pulls {
  double x[32];
  double y[32];
  bool has[32];
  int n = 0;
};

}  // namespace

double formation_force(const bus::Point* chasers, int n, bus::Point escapee) {
  double sx = 0.0;
  double sy = 0.0;
  for (int i = 0; i < n; ++i) {
    double ux = 0.0;
    double uy = 0.0;
    if (!pull(chasers[i], escapee, &ux, &uy)) continue;
    sx += ux;
    sy += uy;
  }
  return std::sqrt(sx * sx + sy * sy);
}

double formation_reward(double delta_force) {
  if (std::isnan(delta_force)) return 0.0;
  // Written as -tanh(dF / 2), which is the same function without overflow of e^dF for large dF.
  return -bus::pmath::tanh(0.5 * delta_force);
}

double slot_offset(bus::Point self, const bus::Point* others, int n, bus::Point escapee) {
  const double me = bus::pmath::atan2(self.y - escapee.y, self.x - escapee.x);
  if (!std::isfinite(me)) return 0.0;
  // Teammates' bearings from the escapee, sorted; the widest gap between neighbours holds the slot.
  double bearings[32];
  int m = 0;
  for (int i = 0; i < n && m < 32; ++i) {
    const double dx = others[i].x - escapee.x;
    const double dy = others[i].y - escapee.y;
    if (!(dx * dx + dy * dy > 0.0) || !std::isfinite(dx) || !std::isfinite(dy)) continue;
    bearings[m++] = bus::pmath::atan2(dy, dx);
  }
  if (m == 0) return 0.0;
  for (int i = 1; i < m; ++i) {  // insertion sort: m is at most a few teammates
    const double b = bearings[i];
    int j = i - 1;
    while (j >= 0 && bearings[j] > b) {
      bearings[j + 1] = bearings[j];
      --j;
    }
    bearings[j + 1] = b;
  }
  double best_gap = -1.0;
  double slot = 0.0;
  for (int i = 0; i < m; ++i) {
    const double from = bearings[i];
    const double to = i + 1 < m ? bearings[i + 1] : bearings[0] + bus::kTwoPi;
    const double gap = to - from;
    if (gap > best_gap) {
      best_gap = gap;
      slot = from + 0.5 * gap;
    }
  }
  return bus::wrap_angle(slot - me);
}

void FormationTracker::reset() {
  has_force_ = false;
  force_ = 0.0;
  slot_ = 0.0;
  self_ = {};
  n_ = 0;
  cycle_ = 0;
}

double FormationTracker::update(uint32_t cycle, const bus::Point* chasers, int n,
                                bool escapee_known, bus::Point escapee) {
  if (!escapee_known || n <= 0 || !std::isfinite(escapee.x) || !std::isfinite(escapee.y)) {
    has_force_ = false;
    slot_ = 0.0;
    return 0.0;
  }
  const bool first = !has_force_ || n != n_ || cycle <= cycle_;
  const bool own = !first && reading_ == FormationReading::kOwn;
  double f = 0.0;
  double delta = 0.0;
  if (own) {
    // F now, and F' with only this chaser moved back to where it was: the teammates' pulls are
    // the same in both, so they are taken once (and summed in the same order as ever).
    Pulls mates;
    mates.n = n < 32 ? n : 32;
    for (int i = 1; i < mates.n; ++i) mates.has[i] = pull(chasers[i], escapee, &mates.x[i], &mates.y[i]);
    const auto force_with = [&](bus::Point self) {
      double sx = 0.0;
      double sy = 0.0;
      double ux = 0.0;
      double uy = 0.0;
      if (pull(self, escapee, &ux, &uy)) {
        sx += ux;
        sy += uy;
      }
      for (int i = 1; i < mates.n; ++i) {
        if (!mates.has[i]) continue;
        sx += mates.x[i];
        sy += mates.y[i];
      }
      return std::sqrt(sx * sx + sy * sy);
    };
    f = n <= 32 ? force_with(chasers[0]) : formation_force(chasers, n, escapee);
    delta = f - force_with(self_);
  } else {
    f = formation_force(chasers, n, escapee);
    delta = f - force_;
  }
  // Only the slot reading needs the slot (its atan2 per teammate is not free on every cycle).
  const double slot =
      reading_ == FormationReading::kSlot ? slot_offset(chasers[0], chasers + 1, n - 1, escapee) : 0.0;
  if (!first && reading_ == FormationReading::kSlot) {
    delta = std::fabs(slot) - std::fabs(slot_offset(self_, chasers + 1, n - 1, escapee));
  }
  has_force_ = true;
  force_ = f;
  slot_ = slot;
  self_ = chasers[0];
  n_ = n;
  cycle_ = cycle;
  return first ? 0.0 : formation_reward(delta);
}

}  // namespace pursuit::agents
