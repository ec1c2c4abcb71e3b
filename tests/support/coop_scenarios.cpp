#include "tests/support/coop_scenarios.hpp"

#include <algorithm>
#include <cmath>

namespace pursuit::coop_test {

bus::Observation escapee_observation(const bus::Pose& escapee, const std::vector<bus::Pose>& chasers,
                                     const ViewFields& fields, uint32_t round, uint32_t cycle,
                                     uint64_t experiment_id) {
  bus::Observation obs;
  obs.experiment_id = experiment_id;
  obs.round = round;
  obs.cycle = cycle;
  obs.robot_id = bus::kEscapeeId;
  obs.pose = escapee;
  obs.wall_distance = 1e3;
  obs.wall_ahead = 1e3;
  for (std::size_t i = 0; i < chasers.size() && obs.percept_count < bus::kMaxPercepts; ++i) {
    const bus::Polar rel = bus::to_polar(escapee, bus::position(chasers[i]));
    uint8_t seen = 0;
    if (rel.distance <= fields.far_range && std::abs(rel.angle) <= fields.far_half_angle) {
      seen |= bus::kFarField;
    }
    if (rel.distance <= fields.near_range) seen |= bus::kNearField;
    if (seen == 0) continue;
    bus::Percept& p = obs.percepts[obs.percept_count++];
    p.id = static_cast<int32_t>(i + 1);
    p.role = bus::Role::kChaser;
    p.fields = seen;
    p.distance = rel.distance;
    p.angle = rel.angle;
  }
  return obs;
}

std::vector<TrackPoint> ctrv_track(const bus::Pose& start, double speed, double turn,
                                   uint32_t cycles, double slip) {
  std::vector<TrackPoint> track;
  bus::Pose p = start;
  for (uint32_t c = 0; c < cycles; ++c) {
    track.push_back({c, p, speed});
    p.heading = bus::wrap_angle(p.heading + turn);
    p.x += speed * std::cos(p.heading + slip);
    p.y += speed * std::sin(p.heading + slip);
  }
  return track;
}

ChaserKinematics chaser_move(int move) {
  constexpr double kTurn = bus::kPi / 6.0;
  switch (static_cast<bus::Move>(move)) {
    case bus::Move::kForward:
      return {5.0, 0.0, 0.0};
    case bus::Move::kTurnLeft:
      return {0.0, kTurn, 0.0};
    case bus::Move::kTurnRight:
      return {0.0, -kTurn, 0.0};
    case bus::Move::kBackward:
      return {-2.5, 0.0, 0.0};
    case bus::Move::kLeftBack:  // travels at +135 degrees: -2.5 along heading - 45 degrees
      return {-2.5, 0.0, -bus::kPi / 4.0};
    case bus::Move::kRightBack:
      return {-2.5, 0.0, bus::kPi / 4.0};
    default:
      return {};
  }
}

}  // namespace pursuit::coop_test

namespace pursuit::coop_test {

std::vector<std::string> KeyRecorder::duplicates() const {
  std::vector<std::string> sorted = keys;
  std::sort(sorted.begin(), sorted.end());
  std::vector<std::string> dups;
  for (std::size_t i = 1; i < sorted.size(); ++i) {
    if (sorted[i] == sorted[i - 1] && (dups.empty() || dups.back() != sorted[i])) dups.push_back(sorted[i]);
  }
  return dups;
}

}  // namespace pursuit::coop_test
