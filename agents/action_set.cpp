#include "agents/action_set.hpp"

#include <cmath>

namespace pursuit::agents {

uint32_t ActionSet::mask(bool target_known) const {
  uint32_t m = (1u << bus::kSimpleMoveCount) - 1u;
  if (advanced_) m |= target_known ? (1u << kHunting) : (1u << kSearching);
  return m;
}

const char* ActionSet::name(uint32_t action) {
  static constexpr const char* kNames[kMaxActions] = {"forward",    "stop",     "turn_left",
                                                      "turn_right", "backward", "left_back",
                                                      "right_back", "hunting",  "searching"};
  return action < kMaxActions ? kNames[action] : "invalid";
}

HuntingParams HuntingParams::from(const ChaserParams& params) {
  HuntingParams h;
  h.macro_length = params.macro_length < 1 ? 1 : params.macro_length;
  h.align = params.hunt_align;
  h.back_distance = params.hunt_back_distance;
  const ChaserReadings readings = params.readings();
  h.reading = readings.hunting;
  h.lead_cycles = params.hunt_lead_cycles;
  h.own_speed = params.own_speed;
  h.search = readings.search;
  return h;
}

bus::Move hunting_move(const HuntingParams& params, const bus::Pose& pose,
                       const bus::Point& target) {
  const bus::Polar rel = bus::to_polar(pose, target);
  const double off = std::fabs(rel.angle);
  if (rel.distance < params.back_distance && off > bus::deg(135.0)) {
    // Backing up is faster than turning around when the escapee is close behind: take the nearest
    // of the three backward directions (180 deg, and 135 deg to the left or right).
    if (off >= bus::deg(157.5)) return bus::Move::kBackward;
    return rel.angle > 0.0 ? bus::Move::kLeftBack : bus::Move::kRightBack;
  }
  if (off > params.align) return rel.angle > 0.0 ? bus::Move::kTurnLeft : bus::Move::kTurnRight;
  return bus::Move::kForward;
}

bus::Point hunting_aim(const HuntingParams& params, const MacroInput& in) {
  if (params.reading != HuntingReading::kIntercept || !in.velocity_known ||
      !std::isfinite(in.velocity.x) || !std::isfinite(in.velocity.y)) {
    return in.target;
  }
  const double d = bus::distance(bus::position(in.pose), in.target);
  double lead = params.own_speed > 0.0 ? d / params.own_speed : params.lead_cycles;
  if (!(lead <= params.lead_cycles)) lead = params.lead_cycles;
  return {in.target.x + lead * in.velocity.x, in.target.y + lead * in.velocity.y};
}

ChaserStep hunting_step(const HuntingParams& params, const MacroInput& in) {
  if (params.reading == HuntingReading::kBearing) {
    return {hunting_move(params, in.pose, in.target), 0.0};
  }
  // Backing onto a close escapee behind beats turning round, whatever the reading.
  const bus::Polar rel = bus::to_polar(in.pose, in.target);
  if (rel.distance < params.back_distance && std::fabs(rel.angle) > bus::deg(135.0)) {
    return {hunting_move(params, in.pose, in.target), 0.0};
  }
  const bus::Polar aim = bus::to_polar(in.pose, hunting_aim(params, in));
  return {bus::Move::kSteer, std::isfinite(aim.angle) ? aim.angle : 0.0};
}

void MacroRunner::start(uint32_t action, const MacroInput& in) {
  action_ = ActionSet::is_macro(action) ? action : 0;
  cycles_ = 0;
  turn_left_ = true;
  if (in.target_known) {
    turn_left_ = bus::to_polar(in.pose, in.target).angle >= 0.0;
  } else if (params_.search == SearchReading::kLastSeen && in.last_known) {
    turn_left_ = bus::to_polar(in.pose, in.last_position).angle >= 0.0;
  }
}

bool MacroRunner::next(const MacroInput& in, ChaserStep* step) {
  if (action_ == 0) return false;
  bool ended = cycles_ >= params_.macro_length;
  if (action_ == kSearching && cycles_ > 0 && in.target_fresh) ended = true;
  // Hunting needs a position; if the estimate was dropped (new round) it cannot go on.
  if (action_ == kHunting && !in.target_known) ended = true;
  if (ended) {
    action_ = 0;
    return false;
  }
  if (action_ == kHunting) {
    *step = hunting_step(params_, in);
  } else {
    *step = {turn_left_ ? bus::Move::kTurnLeft : bus::Move::kTurnRight, 0.0};
  }
  cycles_++;
  return true;
}

}  // namespace pursuit::agents
