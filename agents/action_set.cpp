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

void MacroRunner::start(uint32_t action, const MacroInput& in) {
  action_ = ActionSet::is_macro(action) ? action : 0;
  cycles_ = 0;
  turn_left_ = true;
  if (in.target_known) turn_left_ = bus::to_polar(in.pose, in.target).angle >= 0.0;
}

bool MacroRunner::next(const MacroInput& in, bus::Move* move) {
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
    *move = hunting_move(params_, in.pose, in.target);
  } else {
    *move = turn_left_ ? bus::Move::kTurnLeft : bus::Move::kTurnRight;
  }
  cycles_++;
  return true;
}

}  // namespace pursuit::agents
