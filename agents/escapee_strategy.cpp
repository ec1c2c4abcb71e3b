#include "agents/escapee_strategy.hpp"

#include <algorithm>
#include <cmath>

#include "bus/geometry.hpp"
#include "bus/portable_math.hpp"

namespace pursuit::agents {

namespace {

bus::Action steer(double turn) {
  bus::Action a;
  a.move = bus::Move::kSteer;
  a.turn = bus::wrap_angle(turn);
  return a;
}

bool finite(double v) { return std::isfinite(v); }

// The nearest chaser among the escapee's own percepts; nullptr if it sees none.
const bus::Percept* nearest_chaser(const bus::Observation& obs) {
  const int n = std::min<int>(obs.percept_count, bus::kMaxPercepts);
  const bus::Percept* best = nullptr;
  for (int i = 0; i < n; ++i) {
    const bus::Percept& p = obs.percepts[i];
    if (p.role != bus::Role::kChaser || p.fields == 0) continue;
    if (!finite(p.distance) || !finite(p.angle) || p.distance < 0.0) continue;
    if (best == nullptr || p.distance < best->distance) best = &p;  // ties: the first listed
  }
  return best;
}

}  // namespace

// ---- RandomWalk ----

RandomWalk::RandomWalk(const EscapeeParams& params, uint64_t seed)
    : random_turn_(params.random_turn),
      wall_margin_(params.wall_margin),
      seed_(seed),
      rng_(bus::Rng::split(seed, bus::Stream::kEscapeeRandom, {0})) {}

void RandomWalk::reset_round(uint64_t stream_round) {
  rng_ = bus::Rng::split(seed_, bus::Stream::kEscapeeRandom, {stream_round});
}

bus::Action RandomWalk::step(const bus::Observation& obs) {
  // Exactly one draw per step whatever the branch, so the stream stays aligned with the cycle.
  const double wander = rng_.uniform(-random_turn_, random_turn_);
  if (finite(obs.wall_ahead) && finite(obs.wall_angle) && obs.wall_ahead < wall_margin_) {
    // About to hit a wall: head away from the nearest wall point, still with some wander.
    return steer(obs.wall_angle + bus::kPi + wander);
  }
  return steer(wander);
}

// ---- BackAI ----

BackAI::BackAI(const EscapeeParams& params, uint64_t seed)
    : back_jitter_(params.back_jitter),
      wall_margin_(params.wall_margin),
      wall_slide_(params.wall_slide),
      walk_(params, seed) {}

void BackAI::reset_round(uint64_t stream_round) { walk_.reset_round(stream_round); }

bus::Action BackAI::decide(const bus::Observation& obs) {
  const bus::Percept* chaser = nearest_chaser(obs);
  if (chaser == nullptr) return walk_.step(obs);

  const double jitter = walk_.rng().uniform(-back_jitter_, back_jitter_);
  // "Move in the opposite direction of that chaser": the flee direction, in the escapee's frame.
  double flee = bus::wrap_angle(chaser->angle + bus::kPi + jitter);
  if (wall_slide_ && finite(obs.wall_distance) && finite(obs.wall_angle) &&
      obs.wall_distance < wall_margin_) {
    // Drop the component of the flee direction that points into the wall: the escapee slides along
    // the wall, still moving away from the chaser as far as the wall allows, instead of pinning
    // itself against it.
    const bus::pmath::SinCos wall = bus::pmath::sin_cos(obs.wall_angle);
    const bus::pmath::SinCos away = bus::pmath::sin_cos(flee);
    const double nx = wall.cos;
    const double ny = wall.sin;
    double dx = away.cos;
    double dy = away.sin;
    const double into = dx * nx + dy * ny;
    if (into > 0.0) {
      dx -= into * nx;
      dy -= into * ny;
      if (dx * dx + dy * dy < 1e-12) {
        // Fleeing straight into the wall: take the tangent closer to the current heading (x > 0).
        dx = -ny;
        dy = nx;
        if (dx < 0.0 || (dx == 0.0 && dy < 0.0)) {
          dx = -dx;
          dy = -dy;
        }
      }
      flee = bus::pmath::atan2(dy, dx);
    }
  }
  return steer(flee);
}

// ---- RandomAI ----

RandomAI::RandomAI(const EscapeeParams& params, uint64_t seed) : walk_(params, seed) {}

void RandomAI::reset_round(uint64_t stream_round) { walk_.reset_round(stream_round); }

bus::Action RandomAI::decide(const bus::Observation& obs) { return walk_.step(obs); }

// ---- HumanControl ----

bus::Action keys_to_action(uint8_t keys, double turn) {
  bool up = (keys & bus::kKeyUp) != 0;
  bool down = (keys & bus::kKeyDown) != 0;
  bool left = (keys & bus::kKeyLeft) != 0;
  bool right = (keys & bus::kKeyRight) != 0;
  if (up && down) up = down = false;  // opposite keys cancel
  if (left && right) left = right = false;
  bus::Action a;
  if (up) {
    if (left) return steer(turn);
    if (right) return steer(-turn);
    a.move = bus::Move::kForward;
  } else if (down) {
    a.move = left ? bus::Move::kLeftBack : right ? bus::Move::kRightBack : bus::Move::kBackward;
  } else if (left) {
    a.move = bus::Move::kTurnLeft;
  } else if (right) {
    a.move = bus::Move::kTurnRight;
  } else {
    a.move = bus::Move::kStop;
  }
  return a;
}

HumanControl::HumanControl(const EscapeeParams& params)
    : timeout_cycles_(params.human_timeout_cycles), turn_(params.human_turn) {}

bool HumanControl::input_fresh() const {
  return has_input_ && decisions_ - input_decision_ < timeout_cycles_;
}

bool HumanControl::on_input(const bus::HumanInput& input) {
  // A lower sequence while the held input is fresh is an old sample overtaken by a newer one.
  // An equal one is a resend of the same keys (controllers repeat while a key is held).
  if (input_fresh() && input.sequence < sequence_) return false;
  has_input_ = true;
  keys_ = input.keys;
  sequence_ = input.sequence;
  input_decision_ = decisions_;
  return true;
}

bus::Action HumanControl::decide(const bus::Observation& /*obs*/) {
  const bool fresh = input_fresh();
  decisions_++;
  if (!fresh) {
    bus::Action stop;
    stop.move = bus::Move::kStop;
    return stop;
  }
  return keys_to_action(keys_, turn_);
}

void HumanControl::reset_round(uint64_t /*stream_round*/) {
  // Keys held by a person carry over into the next round; only their age stops them.
}

// ---- factory ----

std::unique_ptr<EscapeeStrategy> make_escapee_strategy(bus::EscapeeStrategy kind,
                                                       const EscapeeParams& params, uint64_t seed) {
  switch (kind) {
    case bus::EscapeeStrategy::kBack:
      return std::make_unique<BackAI>(params, seed);
    case bus::EscapeeStrategy::kRandom:
      return std::make_unique<RandomAI>(params, seed);
    case bus::EscapeeStrategy::kHuman:
      return std::make_unique<HumanControl>(params);
  }
  return nullptr;
}

}  // namespace pursuit::agents
