#pragma once
// Q-learning over the chaser's action set (the paper's Section III.C, Steps 1-6), with
// macro-actions learnt as SMDP options: the reward of a k-cycle option is sum_i gamma^i r_i and the
// next state's value is discounted by gamma^k. Exploration is softmax (Boltzmann) with a
// temperature schedule, or epsilon-greedy, drawn from the per-(robot, round) stream. The per-cycle
// path never allocates.

#include <cstdint>

#include "agents/chaser_params.hpp"
#include "agents/q_table.hpp"
#include "bus/random.hpp"

namespace pursuit::agents {

/// Chooses actions and updates a QTable.
class Learner {
 public:
  /// Learns into `*table` (kept by the caller; must outlive the learner).
  Learner(QTable* table, const ChaserParams& params, int32_t robot_id, uint64_t seed);

  /// Starts a round: exploration from Rng::split(seed, kExploration, {robot_id, stream_round})
  /// (bus::stream_round of the round's observations, so evaluation never shifts training's
  /// streams), the schedule at the table's rounds trained, any pending decision dropped.
  /// Evaluation rounds are greedy and never update.
  void begin_round(uint64_t stream_round, bool evaluation);
  /// Picks an action of `state` among the set bits of `mask` and makes it the pending decision.
  uint32_t decide(uint32_t state, uint32_t mask);
  /// Adds one cycle's reward to the pending decision (R += gamma^k r; k += 1).
  void reward(double r);
  /// Ends the pending decision in `next_state`: Q(s,a) += alpha (R + gamma^k max Q(s',a') -
  /// Q(s,a)), the max over the actions of `next_mask`.
  void complete(uint32_t next_state, uint32_t next_mask);
  /// Ends the pending decision at the end of a round: Q(s,a) += alpha (R - Q(s,a)).
  void terminal();

  /// True between decide() and complete()/terminal().
  bool pending() const { return pending_; }
  /// Cycles of reward the pending decision holds.
  uint32_t pending_cycles() const { return pending_cycles_; }
  /// True in an evaluation round.
  bool evaluation() const { return evaluation_; }
  /// Softmax temperature in force this round.
  double temperature() const { return temperature_; }
  /// Epsilon in force this round.
  double epsilon() const { return epsilon_; }

  /// The greedy action of `state` among `mask` (lowest index on ties).
  uint32_t greedy(uint32_t state, uint32_t mask) const;
  /// The highest Q of `state` among `mask` (0 for an empty mask).
  double max_value(uint32_t state, uint32_t mask) const;
  /// The schedules as functions of rounds trained (for tests and logs).
  static double temperature_at(const ChaserParams& params, uint32_t rounds_trained);
  static double epsilon_at(const ChaserParams& params, uint32_t rounds_trained);

 private:
  uint32_t softmax(uint32_t state, uint32_t mask);
  uint32_t epsilon_greedy(uint32_t state, uint32_t mask);

  QTable* table_;
  ChaserParams params_;
  Exploration exploration_;
  int32_t robot_id_;
  uint64_t seed_;
  bus::Rng rng_;
  bool evaluation_ = false;
  double temperature_ = 1.0;
  double epsilon_ = 0.0;

  bool pending_ = false;
  uint32_t pending_state_ = 0;
  uint32_t pending_action_ = 0;
  double pending_reward_ = 0.0;    // sum of gamma^i r_i so far
  double pending_discount_ = 1.0;  // gamma^k
  uint32_t pending_cycles_ = 0;
};

}  // namespace pursuit::agents
