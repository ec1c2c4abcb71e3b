#pragma once
// The chaser's immediate reward: the paper's Table 1, as a pure function of what changed between
// the previous and the current observation. Every row that fires is added; the itemisation lets
// tests and logs see which rows did. The formation row ("discussed in formation control") is added
// by ChaserNode from the formation tracker, weighted by cooperation.formation_weight.

#include <cstdint>

#include "agents/chaser_params.hpp"
#include "bus/messages.hpp"

namespace pursuit::agents {

/// What one cycle's move led to, from this chaser's point of view.
struct RewardFacts {
  bus::Contact wall_contact = bus::Contact::kNone;      // from the current observation
  bus::Contact teammate_contact = bus::Contact::kNone;  // from the current observation
  bool saw_target_before = false;      // the escapee was in its own view last cycle
  bool sees_target = false;            // ... and is this cycle
  bool distance_known_before = false;  // escapee distance known (own sight or fused) last cycle
  double distance_before = 0.0;
  bool distance_known = false;  // ... and this cycle
  double distance = 0.0;
  bool captured = false;     // the round ended with a capture this cycle
  bool self_captor = false;  // with captured: this chaser seized the escapee
};

/// Table 1, row by row (0 for rows that did not fire).
struct RewardItems {
  double hit_wall = 0.0;
  double hit_wall_repeated = 0.0;
  double wall_freed = 0.0;
  double hit_teammate = 0.0;
  double hit_teammate_repeated = 0.0;
  double teammate_freed = 0.0;
  double lost_target = 0.0;
  double found_target = 0.0;
  double closer = 0.0;
  double seize = 0.0;
  double team_victory = 0.0;

  /// The sum of every row.
  double total() const;
};

/// Every Table 1 row that fired for `facts`, under `readings` (params.readings(), resolved once
/// by the caller: the per-cycle path compares no strings).
RewardItems reward_items(const RewardFacts& facts, const ChaserParams& params,
                         const ChaserReadings& readings);
/// The same, resolving params.readings() on each call (tests, tools).
inline RewardItems reward_items(const RewardFacts& facts, const ChaserParams& params) {
  return reward_items(facts, params, params.readings());
}
/// The sum of reward_items (no itemisation).
inline double reward(const RewardFacts& facts, const ChaserParams& params) {
  return reward_items(facts, params).total();
}

}  // namespace pursuit::agents
