#pragma once
// The chaser's pure core (the paper's Hunter Agent without its bus): one decision cycle from the
// observation and the teammates' reports held at the barrier to the move and the reward items of
// the previous decision. It fuses the escapee estimate, forecasts missing teammates, builds the
// discretizer's state, assembles the Table 1 facts and the formation term, learns, decides and
// runs macro-actions. ChaserNode keeps validation, the barrier and I/O; this needs no bus, no
// clock and no global randomness, so every reading can be tested on its own.

#include <array>
#include <cstdint>

#include "agents/action_set.hpp"
#include "agents/chaser_params.hpp"
#include "agents/discretizer.hpp"
#include "agents/escapee_estimate.hpp"
#include "agents/formation.hpp"
#include "agents/learner.hpp"
#include "agents/q_table.hpp"
#include "agents/rewards.hpp"
#include "agents/teammate_forecast.hpp"
#include "bus/messages.hpp"

namespace pursuit::agents {

/// The teammates' reports of the cycle being decided, by teammate index (Hunter::teammate_id):
/// nullptr for a report that did not come (lost, or the peer deadline passed).
struct HeldReports {
  std::array<const bus::TeamReport*, bus::kMaxChasers> by_mate{};
};

/// What one cycle (or a round's end) gave: the move, and the reward fed to the pending decision.
struct HunterStep {
  ChaserStep step;          // the move to publish (stop at a round's end)
  bool decided = false;     // a new decision was made (not a running macro's next move)
  uint32_t state = 0;       // with decided: the discretized state and the action chosen
  uint32_t action = 0;
  bool rewarded = false;    // the pending decision was rewarded this cycle
  RewardItems reward;       // with rewarded: the Table 1 rows
  double formation = 0.0;   // with rewarded: the weighted formation term added to them
  // What it knew (for the action's trace; viewers and recordings, never the world's physics):
  bool estimate_known = false;  // the fused escapee estimate
  bus::Point estimate;
  int nearest = -1;             // index of the nearest teammate placed (-1: none)
  bool nearest_forecast = false;  // its position is the Kalman forecast (its report is missing)
  bus::Point nearest_position;
};

/// What the previous cycle looked like, for the reward of the move made then.
struct PreviousCycle {
  bool valid = false;
  bool seen = false;            // the escapee was in this chaser's own view
  bool distance_known = false;  // its distance was known (own sight or fused)
  double distance = 0.0;
};

/// The Table 1 facts of a move: `prev` before it, then this cycle's contacts (from `obs`), own
/// sighting and escapee distance (known or not). The one place both a cycle and a round's end
/// build them.
RewardFacts reward_facts(const PreviousCycle& prev, const bus::Observation& obs, bool sees,
                         bool distance_known, double distance);

/// One chaser's decision state across cycles and rounds: learner, macro, escapee estimate,
/// formation tracker, one forecast per teammate, and the previous cycle.
class Hunter {
 public:
  /// Chaser `id` (1..chasers) of a team of `chasers` with `params` (checked by the caller),
  /// exploring from `seed`, learning into `table` (which must outlive it; loaded later is fine).
  Hunter(const ChaserParams& params, int32_t id, int chasers, uint64_t seed, QTable* table);

  /// The state grid and the action set.
  const Discretizer& discretizer() const { return discretizer_; }
  const ActionSet& actions() const { return actions_; }
  /// Teammates, in the order of HeldReports::by_mate (ids ascending, this chaser left out).
  int teammate_count() const { return mate_count_; }
  int32_t teammate_id(int i) const { return mate_ids_[static_cast<std::size_t>(i)]; }
  /// Teammate i's forecast (for its error statistics).
  const TeammateForecast& forecast(int i) const { return forecasts_[static_cast<std::size_t>(i)]; }
  /// The escapee estimate of the latest cycle.
  const EscapeeEstimate& estimate() const { return estimate_; }
  /// True while a macro-action runs.
  bool macro_active() const { return macro_.active(); }

  /// Starts a round: a fresh exploration stream for `stream_round`, greedy when `evaluation`; the
  /// macro, estimate, formation, forecasts and previous cycle are forgotten.
  void begin_round(uint64_t stream_round, bool evaluation);
  /// Decides cycle `obs` (a validated observation of the round begun) with the teammates'
  /// `reports` of the same cycle.
  HunterStep step(const bus::Observation& obs, const HeldReports& reports);
  /// Ends the round: the terminal reward (from the final observation `obs` when it came, else only
  /// the capture facts) and the terminal update. The caller counts the round trained.
  HunterStep end_round(const bus::Observation* obs, bool captured, int32_t captor);

 private:
  ChaserParams params_;
  ChaserReadings readings_;  // resolved once from params_ (before formation_, which uses it)
  int32_t id_;
  Discretizer discretizer_;
  ActionSet actions_;
  Learner learner_;
  MacroRunner macro_;
  EscapeeEstimate estimate_;
  FormationTracker formation_;
  std::array<int32_t, bus::kMaxChasers> mate_ids_{};
  std::array<TeammateForecast, bus::kMaxChasers> forecasts_;
  int mate_count_ = 0;
  PreviousCycle prev_;
  // Where this chaser and its teammates are, this cycle: scratch kept across cycles, because a
  // fresh zeroed array on every step was a measurable part of it.
  std::array<bus::Point, bus::kMaxChasers> team_{};
};

}  // namespace pursuit::agents
