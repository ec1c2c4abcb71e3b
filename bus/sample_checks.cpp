#include "bus/sample_checks.hpp"

#include "bus/bus.hpp"

#include <algorithm>
#include <cmath>

namespace pursuit::bus {
namespace {

// Headings and relative angles are wrapped to (-pi, pi] by their writers; a little slack for rounding.
constexpr double kMaxAngle = 7.0;

bool finite(double v) { return std::isfinite(v); }
bool finite(const Pose& p) { return finite(p.x) && finite(p.y) && finite(p.heading); }

bool angle_ok(double a) { return std::fabs(a) <= kMaxAngle; }

// A robot id as the paper numbers them: escapee -1, chasers 1..kMaxChasers.
bool robot_id_ok(int32_t id) { return id == kEscapeeId || (id >= 1 && id <= kMaxChasers); }

// Chaser ids 1..kMaxChasers as bits 0..kMaxChasers-1 (Trace::reports).
constexpr uint16_t kChaserBits = static_cast<uint16_t>((1u << kMaxChasers) - 1);
// Sight bits: escapee bit 0, chaser i bit i (sight_bit).
constexpr uint16_t kSightBits = static_cast<uint16_t>((1u << (kMaxChasers + 1)) - 1);
constexpr uint8_t kKeyMask = kKeyUp | kKeyDown | kKeyLeft | kKeyRight;
constexpr int kStatusKindCount = 5;
constexpr int kCommandCount = 9;  // kRun .. kLeave
constexpr int kStrategyCount = 3;

std::optional<Reject> check_trace(const Trace& t) {
  if (!finite(t.reward) || !finite(t.estimate_x) || !finite(t.estimate_y) || !finite(t.mate_x) ||
      !finite(t.mate_y)) {
    return Reject::kNotFinite;
  }
  if ((t.mate != 0 && (t.mate < 1 || t.mate > kMaxChasers)) || (t.reports & ~kChaserBits) != 0 ||
      (t.reports_lost & ~kChaserBits) != 0) {
    return Reject::kOutOfRange;
  }
  return std::nullopt;
}

}  // namespace

ArenaBounds::ArenaBounds(double width, double height)
    : width_(width),
      height_(height),
      margin_(0.1 * std::max(width, height)),
      max_distance_(2.0 * (std::sqrt(width * width + height * height) + 2.0 * margin_)) {}

bool ArenaBounds::contains(double x, double y) const {
  const double m = margin_;
  return x >= -m && x <= width_ + m && y >= -m && y <= height_ + m;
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
  const double far = arena.max_distance();
  if (!arena.contains(obs.pose.x, obs.pose.y) || !angle_ok(obs.pose.heading) || std::fabs(obs.speed) > far ||
      std::fabs(obs.wall_distance) > far || !angle_ok(obs.wall_angle) || std::fabs(obs.wall_ahead) > far) {
    return Reject::kOutOfRange;
  }
  for (int i = 0; i < obs.percept_count; ++i) {
    const Percept& p = obs.percepts[i];
    if (!finite(p.distance) || !finite(p.angle)) return Reject::kNotFinite;
    if (!robot_id_ok(p.id) || static_cast<uint8_t>(p.role) > static_cast<uint8_t>(Role::kEscapee) ||
        (p.fields & ~(kFarField | kNearField)) != 0 || p.distance < 0.0 || p.distance > far ||
        !angle_ok(p.angle)) {
      return Reject::kOutOfRange;
    }
  }
  return std::nullopt;
}

std::optional<Reject> check_content(const TeamReport& r, const ArenaBounds& arena) {
  if (r.round == 0) return Reject::kOutOfRange;
  // Every number must be finite, the escapee's too when it was not seen: a NaN is never honest.
  if (!finite(r.pose) || !finite(r.speed) || !finite(r.escapee_distance) || !finite(r.escapee_angle)) {
    return Reject::kNotFinite;
  }
  const double far = arena.max_distance();
  if (!arena.contains(r.pose.x, r.pose.y) || !angle_ok(r.pose.heading) || std::fabs(r.speed) > far ||
      (r.escapee_seen && (r.escapee_distance < 0.0 || r.escapee_distance > far || !angle_ok(r.escapee_angle)))) {
    return Reject::kOutOfRange;
  }
  return std::nullopt;
}

std::optional<Reject> check_content(const Action& a) {
  if (static_cast<uint8_t>(a.move) >= kMoveCount) return Reject::kOutOfRange;
  if (!finite(a.turn)) return Reject::kNotFinite;
  return check_trace(a.trace);
}

std::optional<Reject> check_content(const RobotStatus& s) {
  if (s.link_count > kMaxLinkCounters) return Reject::kOversized;
  if (!robot_id_ok(s.robot_id) || static_cast<uint8_t>(s.kind) >= kStatusKindCount) return Reject::kOutOfRange;
  for (int i = 0; i < s.link_count; ++i) {
    if (static_cast<uint8_t>(s.links[i].topic) >= kTopicCount) return Reject::kOutOfRange;
  }
  if (!finite(s.forecast_mean) || !finite(s.forecast_rms) || !finite(s.forecast_max) ||
      !finite(s.forecast_gap_rms)) {
    return Reject::kNotFinite;
  }
  return std::nullopt;
}

std::optional<Reject> check_content(const WorldState& w) {
  if (w.robot_count > kMaxRobots) return Reject::kOversized;
  if (w.escapee_strategy >= kStrategyCount) return Reject::kOutOfRange;
  for (int i = 0; i < w.robot_count; ++i) {
    if (!finite(w.robots[i].pose)) return Reject::kNotFinite;
    if (!robot_id_ok(w.robots[i].id) || (w.sees[i] & ~kSightBits) != 0) return Reject::kOutOfRange;
    if (const auto why = check_trace(w.traces[i])) return why;
  }
  return std::nullopt;
}

std::optional<Reject> check_content(const Control& c) {
  if (static_cast<uint8_t>(c.command) >= kCommandCount || static_cast<uint8_t>(c.strategy) >= kStrategyCount) {
    return Reject::kOutOfRange;
  }
  if (c.command == Command::kLeave) {
    Origin keep;
    keep.bytes = c.keep;
    if (!robot_id_ok(c.robot) || !keep.known()) return Reject::kOutOfRange;
  }
  return std::nullopt;
}

std::optional<Reject> check_content(const HumanInput& h) {
  if ((h.keys & ~kKeyMask) != 0) return Reject::kOutOfRange;
  return std::nullopt;
}

}  // namespace pursuit::bus
