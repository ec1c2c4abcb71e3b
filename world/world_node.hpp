#pragma once
// The world's side of the protocol (DESIGN.md, "The decision cycle"), written against bus::Bus so
// that the same node runs over LocalBus in one process and over DdsBus in its own: hand-shake,
// lockstep cycles (observe, collect actions, step), rounds with their final observation, greedy
// evaluation at checkpoints, controls, and the bye. The world is the referee: nothing a remote
// process sends can crash or stall it (every sample is validated; every wait has a deadline).

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "bus/bus.hpp"
#include "bus/counters.hpp"
#include "bus/faults.hpp"
#include "bus/messages.hpp"
#include "world/rounds.hpp"
#include "world/run_params.hpp"
#include "world/schedule.hpp"
#include "world/world_params.hpp"
#include "world/world_state.hpp"

namespace spdlog {
class logger;
}

namespace pursuit::world {

using bus::parse_escapee_strategy;  // one definition, beside the enum (bus/messages.hpp)
using bus::escapee_strategy_name;

/// One finished round, as rounds.csv has it.
struct RoundRecord {
  uint32_t round = 0;           // the round number on the wire: training and evaluation rounds
                                // share one increasing sequence
  uint32_t training_round = 0;  // training rounds done including this one (eval: at its checkpoint)
  bool evaluation = false;
  uint32_t eval_index = 0;  // 0-based index within its checkpoint's evaluation
  bool captured = false;
  uint32_t cycles = 0;
  int32_t captor = 0;
  bool stopped = false;  // cut short by a stop command
  bool degraded = false; // cut short because a robot was lost: left out of every capture statistic
  int robot_count = 0;
  std::array<bus::RobotPose, bus::kMaxRobots> start{};  // start poses, slot order
  uint32_t actions_missing = 0;    // (robot, cycle) pairs run as stop: deadline or known loss
  uint32_t samples_rejected = 0;   // samples the world rejected during this round
  uint64_t state_hash = 0;         // state hash at the round's end
};

/// A robot the world lost (its liveliness ran out) during the run.
struct RobotLoss {
  int32_t id = 0;
  uint32_t round = 0;       // wire round it was lost in
  uint32_t cycle = 0;
  double lost_at_s = 0.0;   // seconds since the world started, on the bus clock
  double back_at_s = -1.0;  // when it was back; -1 if never
};

/// What one robot reported in its bye.
struct RobotReport {
  int32_t id = 0;
  bool ready = false;
  bool said_bye = false;
  uint32_t rounds_trained = 0;
  uint32_t deadline_expiries = 0;
  uint32_t save_failures = 0;  // saves of its Q-table it reported failed (kSaveFailed)
  uint32_t duplicates_sent_away = 0;  // second processes with its id told to leave (kLeave)
  std::vector<bus::LinkCounters> links;
  bus::RobotStatus bye;  // the robot's kBye status as received (its forecast errors, counters)
};

/// The whole run, for summary.json.
struct WorldSummary {
  uint64_t experiment_id = 0;
  uint32_t training_rounds = 0;
  uint32_t training_captures = 0;
  double capture_rate = 0.0;  // training captures per training round
  uint32_t eval_rounds = 0;
  uint32_t eval_captures = 0;
  uint64_t cycles = 0;  // decision cycles stepped (all rounds)
  std::vector<CheckpointResult> checkpoints;
  std::array<uint64_t, bus::kRejectCount> rejects{};  // the world's rejects by reason
  std::vector<bus::LinkCounters> links;               // the world's incoming links
  std::vector<RobotReport> robots;                    // slot order: escapee, chasers 1..n
  uint32_t deadline_expiries = 0;                     // the world's action deadlines
  uint64_t actions_missing = 0;
  uint64_t observations_lost = 0;  // observations the world knew fault injection would drop/delay
  uint32_t controls_ignored = 0;   // controls of another experiment, or bad ones
  uint32_t strategy_changes = 0;   // escapee strategy changed while running (its moment is timing)
  bool human_steered = false;      // the escapee was under human control at some point
  uint32_t degraded_rounds = 0;    // rounds cut short by a lost robot (played again, not counted)
  std::vector<RobotLoss> losses;   // every robot lost, in order
  bool stopped = false;            // ended by a stop command
  uint64_t hostile_rejects = 0;    // samples no honest participant sends (bus::hostile), world and robots
  bool deterministic = true;       // no deadline expired, no hostile sample, anywhere (world and every robot)
  std::string error;
};

/// Receives the results as they happen (the tools layer writes rounds.csv and summary.json).
class RoundSink {
 public:
  virtual ~RoundSink() = default;
  /// Called once when every robot is ready and the first round begins: the decision cycles start.
  virtual void on_started() {}
  /// Called once per finished round, before its RoundResult is published.
  virtual void on_round(const RoundRecord& record) = 0;
  /// Called once when the run is over (also after an error).
  virtual void on_finished(const WorldSummary& summary) = 0;
};

/// Receives every cycle of the rounds it asks for (the tools layer writes recordings). A call that
/// throws ends the run with an error, as a failing RoundSink does.
class CycleRecorder {
 public:
  virtual ~CycleRecorder() = default;
  /// A round begins (`record` has its numbers and start poses); true to record it.
  virtual bool begin_round(const RoundRecord& record) = 0;
  /// An observation of a recorded round, as published (one per robot and cycle, and the final one).
  virtual void on_observation(const bus::Observation& observation) = 0;
  /// An action of a recorded round that the world accepted for its cycle.
  virtual void on_action(const bus::Action& action) = 0;
  /// The recorded round is over (`record` as rounds.csv has it).
  virtual void end_round(const RoundRecord& record) = 0;
};

/// The world process's node: owns the truth, runs the rounds, arbitrates everything.
class WorldNode {
 public:
  /// A node on `bus` (self() should be bus::kWorldId). `sink` may be null. Bad params make the
  /// node finish at start() with error() naming the key.
  WorldNode(bus::Bus& bus, const WorldParams& params, const WorldRunParams& run,
            uint64_t experiment_id, std::string config_text, RoundSink* sink);
  ~WorldNode();
  WorldNode(const WorldNode&) = delete;
  WorldNode& operator=(const WorldNode&) = delete;

  /// Records the rounds `recorder` asks for (null: none); set before start().
  void set_recorder(CycleRecorder* recorder) { recorder_ = recorder; }
  /// Subscribes, publishes the Experiment and waits (bounded) for every robot to be ready.
  void start();
  /// Ends the experiment cleanly, as a stop control would: after the current cycle, results flushed,
  /// robots told to save (the mains call it on SIGINT/SIGTERM).
  void request_stop();
  /// True once the run is over (normally, stopped, or on error).
  bool finished() const { return phase_ == Phase::kFinished; }
  /// "" if fine; else why the run failed (e.g. the robots that never became ready).
  std::string error() const { return summary_.error; }
  /// Totals so far; complete once finished().
  const WorldSummary& summary() const { return summary_; }

  /// The truth now (for viewers and tests).
  const WorldState& state() const { return state_; }
  /// True while paused by a control.
  bool paused() const { return paused_; }
  /// The escapee strategy in force for the next observations.
  bus::EscapeeStrategy escapee_strategy() const { return strategy_; }
  /// Pause between cycles in force, ms.
  uint32_t sleep_ms() const { return sleep_ms_; }

 private:
  enum class Phase : uint8_t {
    kIdle,          // constructed
    kHandshake,     // waiting for every robot's ready
    kCycle,         // observations out, collecting the cycle's actions
    kFinalAnswers,  // final observation out, collecting the answers
    kBetween,       // waiting to begin the next cycle or round (pacing or pause)
    kGoodbye,       // last result out, collecting byes
    kFinished,
  };

  void on_status(const bus::RobotStatus& status);
  void on_action(int32_t topic_id, const bus::Action& action);
  void on_control(const bus::Control& control);
  void on_lost(const bus::Lost& lost);
  void on_liveliness(const bus::Liveliness& change);
  void robot_lost(int slot);
  /// A lost robot shows life again (its writer alive, or a ready from its restart): waited for in
  /// poll_rejoin until it is matched both ways.
  void revive(int slot);
  /// Tells a second process speaking as the robot of `slot` to leave (Command::kLeave).
  void send_away(int slot);
  void poll_rejoin();
  void rejoin_timeout();
  void cut_round_degraded();

  bool handshake_complete() const;
  void poll_ready();
  void end_handshake();
  void handshake_timeout();
  void begin_round();
  void publish_observations();
  void arm_deadline();
  void on_deadline(uint64_t token);
  void maybe_advance();
  void advance();
  void wait_or_go();
  void go_on();
  void end_round();
  void end_run_between_rounds();
  void publish_last_marker();
  void goodbye();
  // Every robot that said ready has said bye or is lost.
  bool all_said_bye() const;
  /// Goodbye: the last result goes out again in kLastResultResend, and again, until the phase ends.
  void schedule_resend();
  void publish_state();
  /// True if `c` (from the writer `from`) repeats the last command that writer sent; records it.
  bool repeated_control(const bus::Origin& from, const bus::Control& c);
  void fail(const std::string& message);
  /// Runs a recorder call; a throw ends the run with an error naming the recording.
  template <class F>
  void record(F call);
  void finish();
  uint32_t all_robots_mask() const { return (1u << params_.robot_count()) - 1u; }

  bus::Bus& bus_;
  WorldParams params_;
  WorldRunParams run_;
  uint64_t experiment_id_;
  std::string config_text_;
  RoundSink* sink_;
  CycleRecorder* recorder_ = nullptr;
  bool recording_ = false;  // the recorder takes this round
  // For viewers: whom each slot sensed in the last observation, and its last action's trace.
  std::array<uint16_t, bus::kMaxRobots> sees_{};
  std::array<bus::Trace, bus::kMaxRobots> traces_{};
  bus::Nanos observations_at_ = 0;  // when the cycle's observations went out
  uint32_t cycle_latency_us_ = 0;
  uint32_t acted_ = 0;  // slots whose action for the last stepped cycle arrived
  std::shared_ptr<spdlog::logger> log_;
  RunSchedule schedule_;  // set at start(): which round is next, and what the finished ones count

  Phase phase_ = Phase::kIdle;
  bool subscribed_ = false;
  bool faults_any_ = false;  // any injected fault configured (else no fault decisions needed)
  WorldState state_;
  Moves moves_{};
  bus::Observation obs_{};
  bus::WorldState state_msg_{};

  // The round being played.
  uint32_t round_ = 0;           // wire round number
  bool between_rounds_ = false;   // kBetween after a round (else between two cycles)
  RoundRecord record_{};
  uint64_t rejects_at_round_start_ = 0;

  // The wait for one cycle's actions (bit per slot).
  uint32_t expected_ = 0;   // robots whose observation was sent and not known lost
  uint32_t received_ = 0;
  uint32_t lost_ = 0;       // actions fault injection told us will not come
  uint32_t late_mask_ = 0;  // robots missed by the previous cycle's deadline
  uint64_t wait_token_ = 0;
  bus::TimerId deadline_timer_ = 0;
  bus::TimerId sleep_timer_ = 0;

  // Robots lost (liveliness) and not back yet; the rejoin wait.
  uint32_t dead_ = 0;
  uint32_t revived_ = 0;  // lost robots whose writer is alive again or that said ready again
  std::array<bus::Nanos, bus::kMaxRobots> revived_at_{};  // when each robot was last revived
  uint32_t match_told_ = 0;  // revived robots whose missing match was logged
  // Robots taken back because a writer of theirs matched again, before any action of their trusted
  // participant: that writer may be a restarted process whose ready is still on its way.
  uint32_t unconfirmed_ = 0;
  bus::TimerId rejoin_poll_timer_ = 0;
  bus::TimerId rejoin_timer_ = 0;
  bus::Nanos started_at_ = 0;

  // Hand-shake and bye.
  uint32_t ready_ = 0;
  // Per slot: the participant whose ready the world took as that robot's: its actions are accepted
  // from that participant only. A second participant saying ready as a live robot is remembered
  // and taken over only once the first is lost (a robot restarted before its old lease ran out).
  std::array<bus::Origin, bus::kMaxRobots> ready_from_{};
  std::array<bus::Origin, bus::kMaxRobots> ready_claim_{};
  // Per slot: until when a lost action writer is taken for the second process told to leave
  // (send_away), not for the robot, while a writer of it is still matched.
  std::array<bus::Nanos, bus::kMaxRobots> leaving_until_{};
  static constexpr bus::Nanos kLeaveGrace = 5'000 * bus::kMillis;
  bus::Nanos goodbye_at_ = 0;  // when the goodbye began
  uint32_t bye_ = 0;
  bus::TimerId poll_timer_ = 0;
  bus::TimerId timeout_timer_ = 0;
  bus::TimerId resend_timer_ = 0;  // goodbye: the last result again, for robots that missed it
  bus::RoundResult last_result_;   // the result with last = true, once published

  // Controls.
  bool paused_ = false;
  bool stepping_ = false;  // a step control lets go_on() run one cycle while paused
  bool stop_requested_ = false;
  bus::EscapeeStrategy strategy_ = bus::EscapeeStrategy::kBack;
  uint32_t sleep_ms_ = 0;
  uint32_t relay_sequence_ = 0;
  // The last control sequence of each controller's writer: a controller repeats a command until
  // it sees it done, and a repeat is obeyed once (a few tools at most; the oldest goes first).
  std::vector<std::pair<bus::Origin, uint32_t>> control_seen_;

  WorldSummary summary_;
};

}  // namespace pursuit::world
