#pragma once
// The escapee's strategies, the paper's RunnerAIBase and its subclasses BackAI, RandomAI and
// HumanControl (Section V). Pure: no DDS, no clock; randomness from Rng::split(seed,
// Stream::kEscapeeRandom, {stream round}), so a round's motion depends only on the seed, the round
// (bus::stream_round: the training round, or checkpoint and index in evaluation) and what the
// escapee observed.

#include <cstdint>
#include <memory>

#include "agents/escapee_params.hpp"
#include "bus/messages.hpp"
#include "bus/random.hpp"

namespace pursuit::agents {

/// The paper's RunnerAIBase: decides the escapee's move from its own observation.
class EscapeeStrategy {
 public:
  /// Strategies are owned through this base (make_escapee_strategy).
  virtual ~EscapeeStrategy() = default;
  /// The move for the observation's cycle; the returned Action has move and turn set, the caller
  /// fills in experiment id, round, cycle and robot id.
  virtual bus::Action decide(const bus::Observation& obs) = 0;
  /// Starts a round: reseeds the random stream from bus::stream_round of its observations, so the
  /// round is reproducible on its own and evaluation rounds never shift training's streams.
  virtual void reset_round(uint64_t stream_round) = 0;
  /// Which wire strategy this is.
  virtual bus::EscapeeStrategy kind() const = 0;
};

/// A seeded random walk shared by RandomAI and BackAI's "no chaser seen" case: steer by a uniform
/// turn in [-random_turn, random_turn] each cycle, turning away from a wall that is closer than
/// wall_margin straight ahead.
class RandomWalk {
 public:
  /// A walk with the escapee's parameters and experiment seed; call reset_round before use.
  RandomWalk(const EscapeeParams& params, uint64_t seed);
  /// Reseeds from (seed, kEscapeeRandom, {stream_round}).
  void reset_round(uint64_t stream_round);
  /// One kSteer action (only move and turn set).
  bus::Action step(const bus::Observation& obs);
  /// The round's stream, for strategies that draw more from it (BackAI's jitter).
  bus::Rng& rng() { return rng_; }

 private:
  double random_turn_;
  double wall_margin_;
  uint64_t seed_;
  bus::Rng rng_;
};

/// BackAI: flee directly away from the nearest chaser the escapee itself perceives (its far and
/// near field, i.e. the percepts of its observation); with none perceived, walk randomly. Near a
/// wall the flee direction loses its component into the wall, so the escapee slides along it.
class BackAI final : public EscapeeStrategy {
 public:
  /// BackAI with the escapee's parameters and the experiment seed.
  BackAI(const EscapeeParams& params, uint64_t seed);
  /// The move for this observation (see EscapeeStrategy::decide).
  bus::Action decide(const bus::Observation& obs) override;
  /// Reseeds the round's random stream.
  void reset_round(uint64_t stream_round) override;
  /// bus::EscapeeStrategy::kBack.
  bus::EscapeeStrategy kind() const override { return bus::EscapeeStrategy::kBack; }

 private:
  double back_jitter_;
  double wall_margin_;
  bool wall_slide_;  // false: the literal flee, straight away even into a wall
  RandomWalk walk_;
};

/// RandomAI: the seeded random walk, whatever the chasers do.
class RandomAI final : public EscapeeStrategy {
 public:
  /// RandomAI with the escapee's parameters and the experiment seed.
  RandomAI(const EscapeeParams& params, uint64_t seed);
  /// The move for this observation (see EscapeeStrategy::decide).
  bus::Action decide(const bus::Observation& obs) override;
  /// Reseeds the round's random stream.
  void reset_round(uint64_t stream_round) override;
  /// bus::EscapeeStrategy::kRandom.
  bus::EscapeeStrategy kind() const override { return bus::EscapeeStrategy::kRandom; }

 private:
  RandomWalk walk_;
};

/// HumanControl: steered by the latest arrow keys (up forward, down backward, left/right turn,
/// up+left/right steer forward, down+left/right the paper's left-back/right-back moves). Without
/// input, or when the latest is older than human_timeout_cycles decisions, the escapee stops.
class HumanControl final : public EscapeeStrategy {
 public:
  /// HumanControl with the escapee's parameters.
  explicit HumanControl(const EscapeeParams& params);
  /// Takes a key sample. Returns false (ignored) if it is older than the one held: a lower sequence
  /// number while the held one is still fresh. A restarted controller (lower sequence after the
  /// held input went stale) is accepted.
  bool on_input(const bus::HumanInput& input);
  /// The move the held keys ask for, or kStop without fresh input.
  bus::Action decide(const bus::Observation& obs) override;
  /// Nothing: held keys carry over into the next round.
  void reset_round(uint64_t stream_round) override;
  /// bus::EscapeeStrategy::kHuman.
  bus::EscapeeStrategy kind() const override { return bus::EscapeeStrategy::kHuman; }
  /// A cycle that another strategy decided: ages the held input as a decision would, so that a
  /// switch to HumanControl does not replay keys from long ago.
  void skip_cycle() { decisions_++; }
  /// True if an input is held and is not older than human_timeout_cycles decisions.
  bool input_fresh() const;

 private:
  uint32_t timeout_cycles_;
  double turn_;
  bool has_input_ = false;
  uint8_t keys_ = 0;
  uint32_t sequence_ = 0;
  uint64_t decisions_ = 0;      // decide() calls so far: the clock input age is measured on
  uint64_t input_decision_ = 0;  // decisions_ when the held input arrived
};

/// The action a key set asks for (only move and turn set): the mapping HumanControl uses.
bus::Action keys_to_action(uint8_t keys, double turn);

/// A new strategy of kind `kind` (nullptr if out of range).
std::unique_ptr<EscapeeStrategy> make_escapee_strategy(bus::EscapeeStrategy kind,
                                                       const EscapeeParams& params, uint64_t seed);

}  // namespace pursuit::agents
