#pragma once
// A chaser's side of the protocol (DESIGN.md, "The decision cycle"), written against bus::Bus so
// the same node runs over LocalBus in one process and over DdsBus in its own: the paper's Hunter
// Agent. Per cycle: validate the Observation, publish this chaser's TeamReport (the paper's
// ON_MESSAGE), wait at the barrier for every teammate's report of the cycle (or its loss, or the
// peer deadline), then let its pure core (Hunter) fuse, forecast, reward, learn and decide, and
// publish the Action.

#include <array>
#include <cstdint>
#include <memory>
#include <string>

#include "agents/action_set.hpp"
#include "agents/chaser_params.hpp"
#include "agents/hunter.hpp"
#include "agents/q_table.hpp"
#include "agents/q_table_file.hpp"
#include "agents/rewards.hpp"
#include "agents/teammate_forecast.hpp"
#include "bus/bus.hpp"
#include "bus/sample_checks.hpp"

namespace spdlog {
class logger;
}

namespace pursuit::agents {

/// The paper's Hunter Agent: one Q-learning chaser on a bus.
class ChaserNode {
 public:
  /// Chaser `id` (1..chasers) of a team of `chasers`, on `bus` (whose self() must be `id`), for
  /// experiment `experiment_id`; randomness from `seed`; its Q-table kept by `store`. Bad
  /// arguments or parameters make error() non-empty and finished() true; start() then does nothing.
  ChaserNode(bus::Bus& bus, int32_t id, const ChaserParams& params, int chasers,
             uint64_t experiment_id, uint64_t seed, QTableStore store);
  ~ChaserNode();
  ChaserNode(const ChaserNode&) = delete;
  ChaserNode& operator=(const ChaserNode&) = delete;

  /// The shape of the Q-table a chaser with `params` uses (for checking tables before a run).
  static QTableShape table_shape(const ChaserParams& params);
  /// Loads the Q-table (an error ends the node: finished() with error()), subscribes (obs/<id>,
  /// teammates' reports, round, control, losses), then polls until the teammates read its reports
  /// and the world its actions and status, and publishes RobotStatus kReady.
  void start();
  /// The experiment's injected faults (the same FaultParams given to the buses' set_faults). Fault
  /// decisions are a pure function of the sample's key, so the barrier knows which teammates'
  /// observations were dropped or delayed, and does not wait for reports that cannot come.
  void set_faults(const bus::FaultParams& faults) {
    faults_ = faults;
    faulty_ = faults_.any();
  }
  /// The participant that published the Experiment this chaser joined: its observations, round
  /// results and controls are accepted from that participant only. Unset (in one process), the
  /// writer of the first accepted observation is taken as the world. Set before start().
  void set_world(const bus::Origin& world) { world_ = world; }
  /// Saves the Q-table now (kSaving, atomic write, kSaved). "" or the one-line error.
  std::string save();

  /// True after the bye (last round, or a stop from the world), or after a fatal error.
  bool finished() const { return finished_; }
  /// "" while healthy; else why the node stopped (or, for a failed save, why it failed).
  const std::string& error() const { return error_; }
  /// True if the node finished because the world was lost (its observation writer's liveliness
  /// ran out); the table was saved first. error() says so in one line.
  bool world_lost() const { return world_lost_; }
  /// True once kReady was published.
  bool ready() const { return ready_; }

  /// The Q-table (for tools, tests and the run summary).
  const QTable& table() const { return table_; }
  /// The state grid's signature (stored in the Q-table file).
  uint64_t signature() const { return signature_; }
  /// Decisions made (macro continuation cycles excluded).
  uint64_t decisions() const { return decisions_; }
  /// Actions published (round_over answers included).
  uint64_t actions_sent() const { return actions_sent_; }
  /// Barriers that went on because the peer deadline expired with a report missing.
  uint64_t deadline_expiries() const { return deadline_expiries_; }
  /// Barriers that had to wait for a report at all (timer armed).
  uint64_t barrier_waits() const { return barrier_waits_; }
  /// Rounds whose end this node handled (terminal update done).
  uint32_t rounds_done() const { return rounds_done_; }
  /// The Table 1 rows of the latest reward, and the formation term added to it.
  const RewardItems& last_reward() const { return last_reward_; }
  double last_formation_reward() const { return last_formation_; }
  /// The state and action of the latest decision.
  uint32_t last_state() const { return last_state_; }
  uint32_t last_action() const { return last_action_; }
  /// Forecast errors summed over every teammate.
  ForecastErrorStats forecast_errors() const;

 private:
  /// A report held for the barrier: (round, cycle) and whether it is present or known lost.
  struct Held {
    bool present = false;
    bus::TeamReport report;
  };
  struct Mate {
    int32_t id = 0;
    Held current;       // report of the cycle being decided
    Held ahead;         // a report of a later cycle that came before our own observation
    bool lost = false;  // the current cycle's report was dropped or delayed by fault injection
    bool gone = false;  // its report writer lost liveliness (crashed or frozen): not waited for
    uint32_t lost_ahead_round = 0;  // a later cycle's loss notice (round 0 = none)
    uint32_t lost_ahead_cycle = 0;
  };

  void poll_ready();
  void on_observation(const bus::Observation& obs);
  void on_report(int32_t topic_id, const bus::TeamReport& report);
  void on_lost(const bus::Lost& lost);
  void on_liveliness(const bus::Liveliness& change);
  void on_round(const bus::RoundResult& result);
  void on_control(const bus::Control& control);
  bool accept(const bus::Observation& obs);
  bool from_world() const;
  void enter_cycle(const bus::Observation& obs);
  void try_pass_barrier(bool force);
  void on_deadline();
  void decide();
  void finish_round(const bus::Observation* obs, bool captured, int32_t captor);
  void begin_round(const bus::Observation& obs);
  void publish_action(const bus::Observation& obs, const ChaserStep& step);
  void publish_status(bus::StatusKind kind);
  void say_bye();
  Mate* mate(int32_t id);

  bus::Bus& bus_;
  int32_t id_;
  ChaserParams params_;
  bus::ArenaBounds arena_;  // what a sample's positions must fit (bus/sample_checks.hpp)
  int chasers_;
  uint64_t experiment_id_;
  uint64_t seed_;
  QTableStore store_;
  std::shared_ptr<spdlog::logger> log_;
  bus::HandlerFailed log_failure_;  // what bus::guarded does with a handler's exception: log it
  std::string error_;
  bus::FaultParams faults_;
  bool faulty_ = false;

  QTable table_;  // declared before hunter_, which learns into it
  Hunter hunter_;
  uint64_t signature_ = 0;
  std::array<Mate, bus::kMaxChasers> mates_;  // by the hunter's teammate index
  bus::Trace trace_;  // what decide() knew, sent with its action
  int mate_count_ = 0;

  bool started_ = false;
  bool ready_ = false;
  bool finished_ = false;
  bool world_lost_ = false;
  bus::Origin world_;         // the world's participant (see set_world)
  uint32_t latest_round_ = 0;  // the latest round the world's results told of
  bus::TimerId poll_timer_ = 0;
  bus::TimerId deadline_timer_ = 0;

  // The latest accepted observation, (round, cycle, round_over): later ones only are accepted.
  bool have_obs_ = false;
  bus::Observation obs_;
  bool waiting_ = false;  // at the barrier of obs_

  // Learning round in progress.
  uint32_t round_ = 0;
  bool round_open_ = false;      // begun, terminal update not yet done
  uint32_t finished_round_ = 0;  // the latest round whose terminal update was done
  bool evaluation_ = false;
  uint32_t saved_rounds_ = 0;  // rounds_trained of the table on disk (at open, or the last save)

  uint64_t decisions_ = 0;
  uint64_t actions_sent_ = 0;
  uint64_t deadline_expiries_ = 0;
  uint64_t barrier_waits_ = 0;
  uint32_t rounds_done_ = 0;
  RewardItems last_reward_;
  double last_formation_ = 0.0;
  uint32_t last_state_ = 0;
  uint32_t last_action_ = 0;
};

}  // namespace pursuit::agents
