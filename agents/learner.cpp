#include "agents/learner.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "bus/portable_math.hpp"

namespace pursuit::agents {

Learner::Learner(QTable* table, const ChaserParams& params, int32_t robot_id, uint64_t seed)
    : table_(table),
      params_(params),
      exploration_(params.exploration_kind()),
      robot_id_(robot_id),
      seed_(seed),
      rng_(bus::Rng::split(seed, bus::Stream::kExploration, {robot_key(robot_id), 0})) {}

double Learner::temperature_at(const ChaserParams& p, uint32_t rounds_trained) {
  if (p.temperature_rounds == 0 || rounds_trained >= p.temperature_rounds) return p.temperature_end;
  const double f = static_cast<double>(rounds_trained) / p.temperature_rounds;
  // Geometric: the temperature's scale matters, not its difference.
  return p.temperature_start * bus::pmath::pow(p.temperature_end / p.temperature_start, f);
}

double Learner::epsilon_at(const ChaserParams& p, uint32_t rounds_trained) {
  if (p.epsilon_rounds == 0 || rounds_trained >= p.epsilon_rounds) return p.epsilon_end;
  const double f = static_cast<double>(rounds_trained) / p.epsilon_rounds;
  return p.epsilon_start + (p.epsilon_end - p.epsilon_start) * f;
}

void Learner::begin_round(uint64_t stream_round, bool evaluation) {
  rng_ = bus::Rng::split(seed_, bus::Stream::kExploration, {robot_key(robot_id_), stream_round});
  evaluation_ = evaluation;
  temperature_ = temperature_at(params_, table_->rounds_trained());
  epsilon_ = epsilon_at(params_, table_->rounds_trained());
  pending_ = false;
}

uint32_t Learner::greedy(uint32_t state, uint32_t mask) const {
  const double* q = table_->row(state);
  uint32_t best = 0;
  double best_q = -std::numeric_limits<double>::infinity();
  bool any = false;
  for (uint32_t a = 0; a < std::min<uint32_t>(table_->actions(), 32); ++a) {
    if (!(mask & (1u << a))) continue;
    if (!any || q[a] > best_q) {
      best = a;
      best_q = q[a];
      any = true;
    }
  }
  return best;
}

double Learner::max_value(uint32_t state, uint32_t mask) const {
  const double* q = table_->row(state);
  double best = -std::numeric_limits<double>::infinity();
  for (uint32_t a = 0; a < std::min<uint32_t>(table_->actions(), 32); ++a) {
    if (mask & (1u << a)) best = std::max(best, q[a]);
  }
  return std::isfinite(best) ? best : 0.0;
}

uint32_t Learner::softmax(uint32_t state, uint32_t mask) {
  const double* q = table_->row(state);
  const uint32_t n = std::min<uint32_t>(table_->actions(), 32);
  const double top = max_value(state, mask);
  double weight[32];  // at most 32 actions fit a mask
  double sum = 0.0;
  for (uint32_t a = 0; a < n; ++a) {
    weight[a] = (mask & (1u << a)) ? bus::pmath::exp((q[a] - top) / temperature_) : 0.0;
    sum += weight[a];
  }
  double u = rng_.uniform() * sum;
  uint32_t last = 0;
  for (uint32_t a = 0; a < n; ++a) {
    if (weight[a] <= 0.0) continue;
    last = a;
    if (u < weight[a]) return a;
    u -= weight[a];
  }
  return last;  // rounding left u just above the last weight
}

uint32_t Learner::epsilon_greedy(uint32_t state, uint32_t mask) {
  if (rng_.uniform() >= epsilon_) return greedy(state, mask);
  uint32_t available[32];
  uint32_t count = 0;
  for (uint32_t a = 0; a < std::min<uint32_t>(table_->actions(), 32); ++a) {
    if (mask & (1u << a)) available[count++] = a;
  }
  return count == 0 ? 0 : available[rng_.below(count)];
}

uint32_t Learner::decide(uint32_t state, uint32_t mask) {
  mask &= table_->actions() >= 32 ? ~0u : ((1u << table_->actions()) - 1u);
  if (mask == 0) mask = 1u;  // nothing available: the first simple move (forward)
  uint32_t action = 0;
  if (evaluation_) {
    action = greedy(state, mask);
  } else if (exploration_ == Exploration::kEpsilon) {
    action = epsilon_greedy(state, mask);
  } else {
    action = softmax(state, mask);
  }
  pending_ = true;
  pending_state_ = state;
  pending_action_ = action;
  pending_reward_ = 0.0;
  pending_discount_ = 1.0;
  pending_cycles_ = 0;
  return action;
}

void Learner::reward(double r) {
  if (!pending_ || !std::isfinite(r)) return;
  pending_reward_ += pending_discount_ * r;
  pending_discount_ *= params_.discount;
  pending_cycles_++;
}

void Learner::complete(uint32_t next_state, uint32_t next_mask) {
  if (!pending_) return;
  pending_ = false;
  if (evaluation_) return;
  double& q = table_->at(pending_state_, pending_action_);
  const double target = pending_reward_ + pending_discount_ * max_value(next_state, next_mask);
  q += params_.learning_rate * (target - q);
}

void Learner::terminal() {
  if (!pending_) return;
  pending_ = false;
  if (evaluation_) return;
  double& q = table_->at(pending_state_, pending_action_);
  q += params_.learning_rate * (pending_reward_ - q);
}

}  // namespace pursuit::agents
