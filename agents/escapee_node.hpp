#pragma once
// The escapee's side of the protocol (DESIGN.md, "The decision cycle"), written against bus::Bus so
// the same node runs over LocalBus in one process and over DdsBus in its own: hand-shake, then
// answer every Observation with an Action for that cycle, say bye after the last round.

#include <array>
#include <cstdint>
#include <memory>
#include <string>

#include "agents/escapee_params.hpp"
#include "agents/escapee_strategy.hpp"
#include "bus/bus.hpp"
#include "bus/sample_checks.hpp"

namespace spdlog {
class logger;
}

namespace pursuit::agents {

/// The paper's RunnerAgent: holds every strategy and answers the world with the one in force.
class EscapeeNode {
 public:
  /// A node on `bus` (whose self() must be bus::kEscapeeId) for experiment `experiment_id`,
  /// drawing randomness from `seed`. Bad parameters make error() non-empty; start() then does nothing.
  EscapeeNode(bus::Bus& bus, const EscapeeParams& params, uint64_t experiment_id, uint64_t seed);
  /// Cancels the hand-shake poll timer, if pending.
  ~EscapeeNode();
  EscapeeNode(const EscapeeNode&) = delete;
  EscapeeNode& operator=(const EscapeeNode&) = delete;

  /// Subscribes (obs/-1, round, control, human), then polls every ready_poll_ms until the world
  /// reads pursuit/action/-1 and pursuit/status, and publishes RobotStatus kReady.
  void start();
  /// True after the bye was sent (last round over, or a stop command).
  bool finished() const { return finished_; }
  /// The participant that published the Experiment this escapee joined: observations, round
  /// results and controls are accepted from it only. Unset (in one process), the writer of the
  /// first accepted observation is taken as the world. Set before start().
  void set_world(const bus::Origin& world) { world_ = world; }
  /// "" while healthy; else why the node cannot run.
  const std::string& error() const { return error_; }
  /// True once kReady was published.
  bool ready() const { return ready_; }

  /// Actions published so far (answers to observations, round_over ones included).
  uint64_t actions_sent() const { return actions_sent_; }
  /// Rounds whose final (round_over) observation was answered.
  uint32_t rounds_done() const { return rounds_done_; }
  /// The strategy used for the latest answered observation.
  bus::EscapeeStrategy strategy() const { return strategy_; }

 private:
  void poll_ready();
  void on_observation(const bus::Observation& obs);
  void on_round(const bus::RoundResult& result);
  void on_control(const bus::Control& control);
  void on_human(const bus::HumanInput& input);
  /// Rejects (and counts) an observation that is invalid, stale or a duplicate.
  bool accept(const bus::Observation& obs);
  bool from_world() const;
  EscapeeStrategy& strategy_for(bus::EscapeeStrategy kind, const bus::Observation& obs);
  void say_bye();

  bus::Bus& bus_;
  EscapeeParams params_;
  bus::ArenaBounds arena_;  // what a sample's positions must fit (bus/sample_checks.hpp)
  uint64_t experiment_id_;
  std::shared_ptr<spdlog::logger> log_;
  std::string error_;

  BackAI back_;
  RandomAI random_;
  HumanControl human_;
  std::array<uint32_t, 3> reset_for_round_{};  // round each strategy was last reset for (0 = never)
  bus::EscapeeStrategy strategy_ = bus::EscapeeStrategy::kBack;

  bool started_ = false;
  bool ready_ = false;
  bool finished_ = false;
  bus::TimerId poll_timer_ = 0;
  bool answered_any_ = false;
  uint32_t last_round_ = 0;  // (round, cycle, round_over) of the latest answered observation
  uint32_t last_cycle_ = 0;
  bool last_over_ = false;
  uint32_t last_result_round_ = 0;
  bus::Origin world_;  // the world's participant (see set_world)
  uint64_t actions_sent_ = 0;
  uint32_t rounds_done_ = 0;
};

}  // namespace pursuit::agents
