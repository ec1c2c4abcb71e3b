#include "agents/escapee_estimate.hpp"

#include <cmath>

namespace pursuit::agents {

namespace {

bool finite_sighting(const bus::Pose& from, double distance, double angle) {
  return std::isfinite(from.x) && std::isfinite(from.y) && std::isfinite(from.heading) &&
         std::isfinite(distance) && std::isfinite(angle) && distance >= 0.0;
}

}  // namespace

EscapeeEstimate::EscapeeEstimate(uint32_t memory_cycles, double velocity_smoothing)
    : memory_cycles_(memory_cycles), velocity_smoothing_(velocity_smoothing) {}

void EscapeeEstimate::reset() {
  cycle_ = 0;
  own_ = false;
  team_count_ = 0;
  team_age_ = 0;
  team_sum_ = {};
  has_fix_ = false;
  fix_position_ = {};
  fix_cycle_ = 0;
  current_ = {};
  has_velocity_ = false;
  velocity_ = {};
}

void EscapeeEstimate::begin_cycle(uint32_t cycle) {
  cycle_ = cycle;
  own_ = false;
  team_count_ = 0;
  team_age_ = 0;
  team_sum_ = {};
}

void EscapeeEstimate::add_own(const bus::Pose& self, double distance, double angle) {
  if (!finite_sighting(self, distance, angle)) return;
  own_ = true;
  own_position_ = bus::from_polar(self, {distance, angle});
}

void EscapeeEstimate::add_teammate(uint32_t report_cycle, const bus::Pose& reporter,
                                   double distance, double angle) {
  if (!finite_sighting(reporter, distance, angle) || report_cycle > cycle_) return;
  const uint32_t age = cycle_ - report_cycle;
  // Keep only the freshest teammate sightings: an older one would pull the average backwards.
  if (team_count_ > 0 && age > team_age_) return;
  if (team_count_ > 0 && age < team_age_) {
    team_count_ = 0;
    team_sum_ = {};
  }
  const bus::Point p = bus::from_polar(reporter, {distance, angle});
  team_age_ = age;
  team_sum_.x += p.x;
  team_sum_.y += p.y;
  team_count_++;
}

void EscapeeEstimate::add_report(const bus::TeamReport& report) {
  if (!report.escapee_seen) return;
  add_teammate(report.cycle, report.pose, report.escapee_distance, report.escapee_angle);
}

EscapeeFix EscapeeEstimate::fuse() {
  EscapeeFix fix;
  if (own_) {
    fix = {true, own_position_, 0, EstimateSource::kSelf, 1};
  } else if (team_count_ > 0) {
    const double n = static_cast<double>(team_count_);
    fix = {true, {team_sum_.x / n, team_sum_.y / n}, team_age_,
           team_age_ == 0 ? EstimateSource::kTeammate : EstimateSource::kPrediction, team_count_};
  }
  // A late teammate sighting older than the held fix must not replace it.
  const bool newer = fix.known && (!has_fix_ || cycle_ - fix.age >= fix_cycle_);
  if (newer) {
    const uint32_t at = cycle_ - fix.age;
    if (has_fix_ && at > fix_cycle_ && at - fix_cycle_ <= memory_cycles_) {
      const double dt = static_cast<double>(at - fix_cycle_);
      const bus::Point raw{(fix.position.x - fix_position_.x) / dt,
                           (fix.position.y - fix_position_.y) / dt};
      if (has_velocity_) {
        const double a = velocity_smoothing_;
        velocity_ = {a * raw.x + (1.0 - a) * velocity_.x, a * raw.y + (1.0 - a) * velocity_.y};
      } else {
        velocity_ = raw;
      }
      has_velocity_ = true;
    } else if (has_fix_ && at > fix_cycle_) {
      has_velocity_ = false;  // fixes too far apart to say how it moves now
    }
    has_fix_ = true;
    fix_position_ = fix.position;
    fix_cycle_ = cycle_ - fix.age;
  } else if (has_fix_ && cycle_ >= fix_cycle_ && cycle_ - fix_cycle_ <= memory_cycles_) {
    fix = {true, fix_position_, cycle_ - fix_cycle_,
           cycle_ == fix_cycle_ ? current_.source : EstimateSource::kPrediction, 1};
  } else {
    fix = {};
  }
  if (fix.known && fix.age > memory_cycles_) fix = {};
  current_ = fix;
  return fix;
}

bool EscapeeEstimate::velocity(bus::Point* v) const {
  if (!has_velocity_ || !has_fix_ || cycle_ < fix_cycle_ || cycle_ - fix_cycle_ > memory_cycles_) {
    return false;
  }
  *v = velocity_;
  return true;
}

bool EscapeeEstimate::last_fix(bus::Point* p) const {
  if (!has_fix_) return false;
  *p = fix_position_;
  return true;
}

bus::Polar EscapeeEstimate::relative_to(const bus::Pose& self) const {
  if (!current_.known) return {};
  return bus::to_polar(self, current_.position);
}

}  // namespace pursuit::agents
