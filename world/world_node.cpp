#include "world/world_node.hpp"

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <bitset>
#include <cmath>
#include <exception>
#include <utility>

#include "bus/sample_checks.hpp"
#include "world/physics.hpp"
#include "world/sensing.hpp"

namespace pursuit::world {
namespace {

// How often the hand-shake re-checks that every robot's observation topic has a reader.
constexpr bus::Nanos kReadyPoll = 10 * bus::kMillis;
// A robot alive again but not yet matched both ways for this long is logged (once).
constexpr bus::Nanos kHalfMatchedWarn = 2000 * bus::kMillis;
// While robots have not said bye, the last result goes out again this often: a robot whose reader
// was matched again after the result was sent (discovery dropped it under packet loss) never got
// it, and a reliable, volatile writer does not send old samples to a reader matched late.
constexpr bus::Nanos kLastResultResend = 500 * bus::kMillis;
// How long a world ending its run waits for robots that never said ready to hear the last result.
constexpr bus::Nanos kNeverReadyGrace = 1000 * bus::kMillis;

std::shared_ptr<spdlog::logger> world_logger() {
  std::shared_ptr<spdlog::logger> log = spdlog::get("world");
  if (log) return log;
  try {
    return spdlog::stderr_color_mt("world");
  } catch (const spdlog::spdlog_ex&) {
    return spdlog::get("world");  // registered by another node in this process meanwhile
  }
}

int popcount(uint32_t mask) { return static_cast<int>(std::bitset<32>(mask).count()); }

std::string robot_name(int32_t id) {
  return id == bus::kEscapeeId ? std::string("escapee (-1)") : "chaser " + std::to_string(id);
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// WorldNode: construction and hand-shake

WorldNode::WorldNode(bus::Bus& bus, const WorldParams& params, const WorldRunParams& run,
                     uint64_t experiment_id, std::string config_text, RoundSink* sink)
    : bus_(bus),
      params_(params),
      run_(run),
      experiment_id_(experiment_id),
      config_text_(std::move(config_text)),
      sink_(sink),
      log_(world_logger()) {
  summary_.experiment_id = experiment_id;
  sleep_ms_ = run.sleep_ms;
  paused_ = run.start_paused;
}

template <class F>
void WorldNode::record(F call) {
  try {
    call();
  } catch (const std::exception& e) {
    // A recording that cannot be kept (a full disk) ends the run, as a failing results file does.
    log_->error("recording failed: {}", e.what());
    if (summary_.error.empty()) summary_.error = std::string("recording: ") + e.what();
    recorder_ = nullptr;
    recording_ = false;
    stop_requested_ = true;
  }
}

WorldNode::~WorldNode() {
  // Timers hold `this`: cancel what is pending so a bus that outlives the node never calls it.
  if (poll_timer_ != 0) bus_.cancel_timer(poll_timer_);
  if (timeout_timer_ != 0) bus_.cancel_timer(timeout_timer_);
  if (deadline_timer_ != 0) bus_.cancel_timer(deadline_timer_);
  if (sleep_timer_ != 0) bus_.cancel_timer(sleep_timer_);
  if (rejoin_poll_timer_ != 0) bus_.cancel_timer(rejoin_poll_timer_);
  if (rejoin_timer_ != 0) bus_.cancel_timer(rejoin_timer_);
  // Handlers hold `this` too: replace them with no-ops (the Bus has no unsubscribe).
  if (!subscribed_) return;
  bus_.subscribe(bus::Handler<bus::RobotStatus>([](const bus::RobotStatus&) {}));
  bus_.subscribe(bus::Handler<bus::Control>([](const bus::Control&) {}));
  for (int slot = 0; slot < params_.robot_count(); ++slot) {
    bus_.subscribe(id_of(slot), bus::Handler<bus::Action>([](const bus::Action&) {}));
  }
  bus_.on_lost([](const bus::Lost&) {});
  bus_.on_liveliness([](const bus::Liveliness&) {});
}

void WorldNode::start() {
  if (phase_ != Phase::kIdle) return;
  std::string err = params_.check();
  if (err.empty()) err = run_.check();
  if (err.empty() && config_text_.size() > bus::kMaxConfigText) {
    err = "config text (" + std::to_string(config_text_.size()) + " bytes) exceeds the " +
          std::to_string(bus::kMaxConfigText) + "-byte bound of pursuit/experiment";
  }
  if (!err.empty()) {
    fail(err);
    return;
  }
  schedule_ = RunSchedule(run_);
  parse_escapee_strategy(run_.escapee_strategy, &strategy_);
  summary_.human_steered = strategy_ == bus::EscapeeStrategy::kHuman;
  const int n = params_.robot_count();
  summary_.robots.clear();
  for (int slot = 0; slot < n; ++slot) {
    RobotReport report;
    report.id = id_of(slot);
    summary_.robots.push_back(report);
  }

  bus_.set_faults(run_.faults);
  faults_any_ = run_.faults.any();
  // Nothing may escape a handler (bus::guarded): one that throws ends the run with its error.
  const bus::HandlerFailed end_with = [this](const std::string& why) { fail(why); };
  bus_.subscribe(bus::Handler<bus::RobotStatus>([this, end_with](const bus::RobotStatus& s) {
    bus::guarded(end_with, "status", [&] { on_status(s); });
  }));
  bus_.subscribe(bus::Handler<bus::Control>([this, end_with](const bus::Control& c) {
    bus::guarded(end_with, "control", [&] { on_control(c); });
  }));
  for (int slot = 0; slot < n; ++slot) {
    const int32_t id = id_of(slot);
    bus_.subscribe(id, bus::Handler<bus::Action>([this, id, end_with](const bus::Action& a) {
      bus::guarded(end_with, "action", [&] { on_action(id, a); });
    }));
  }
  bus_.on_lost([this, end_with](const bus::Lost& lost) { bus::guarded(end_with, "loss", [&] { on_lost(lost); }); });
  bus_.on_liveliness([this, end_with](const bus::Liveliness& change) {
    bus::guarded(end_with, "liveliness", [&] { on_liveliness(change); });
  });
  subscribed_ = true;
  started_at_ = bus_.now();

  bus_.publish(bus::Experiment{experiment_id_, config_text_});
  phase_ = Phase::kHandshake;
  log_->info("experiment {:016x}: waiting for {} chasers and the escapee", experiment_id_,
             params_.chasers);
  timeout_timer_ = bus_.set_timer(static_cast<bus::Nanos>(run_.ready_timeout_ms) * bus::kMillis,
                                  [this] {
                                    timeout_timer_ = 0;
                                    handshake_timeout();
                                  });
  poll_ready();
}

bool WorldNode::handshake_complete() const {
  // Both ends of every per-cycle link: the robot's reader of its observations and our reader of
  // its actions. (Asked before the ready check, so our observation writers exist from the first
  // poll on and the robots can see them before they say ready.)
  bool matched = true;
  for (int slot = 0; slot < params_.robot_count(); ++slot) {
    matched = bus_.matched_readers(bus::Topic::kObservation, id_of(slot)) >= 1 && matched;
    matched = matched && bus_.matched_writers(bus::Topic::kAction, id_of(slot)) >= 1;
  }
  // And the relay of `save`: our pursuit/control writer, made at its first use, was matched only
  // after the first relay had gone out, and a secured run never confirmed a save. Made here, it
  // is matched by every robot's reader before cycle 0.
  matched = bus_.matched_readers(bus::Topic::kControl) >= params_.robot_count() && matched;
  // The round results' writer is made here too (the world waits for no reader of it): a watcher
  // that joined early, such as a run held by run.start_paused, matches it before round 1 ends.
  bus_.matched_readers(bus::Topic::kRound);
  return matched && ready_ == all_robots_mask();
}

void WorldNode::poll_ready() {
  if (phase_ != Phase::kHandshake) return;
  if (handshake_complete()) {
    end_handshake();
    return;
  }
  poll_timer_ = bus_.set_timer(kReadyPoll, [this] {
    poll_timer_ = 0;
    poll_ready();
  });
}

void WorldNode::end_handshake() {
  if (poll_timer_ != 0) bus_.cancel_timer(poll_timer_);
  if (timeout_timer_ != 0) bus_.cancel_timer(timeout_timer_);
  poll_timer_ = 0;
  timeout_timer_ = 0;
  log_->info("all robots ready: {} training rounds, {} evaluation rounds per checkpoint",
             run_.rounds, run_.eval_rounds);
  if (sink_ != nullptr) sink_->on_started();
  if (stop_requested_ || run_.rounds == 0) {
    end_run_between_rounds();
    return;
  }
  if (paused_) {
    // run.start_paused (or a pause during the hand-shake): the first round begins on run or
    // resume (go_on), or a step, as the paper's window starts on its Run button.
    between_rounds_ = true;
    phase_ = Phase::kBetween;
    log_->info("paused before the first round: waiting for run (pursuit ctl run, or Run on the web page)");
    publish_state();
    return;
  }
  begin_round();
}

void WorldNode::handshake_timeout() {
  if (phase_ != Phase::kHandshake) return;
  std::string missing;
  for (int slot = 0; slot < params_.robot_count(); ++slot) {
    const int32_t id = id_of(slot);
    std::string why;
    if (!(ready_ & (1u << slot))) {
      why = robot_name(id);
    } else if (bus_.matched_readers(bus::Topic::kObservation, id) < 1) {
      why = robot_name(id) + " (ready, but nothing reads " +
            bus::topic_name(bus::Topic::kObservation, id) + ")";
    } else if (bus_.matched_writers(bus::Topic::kAction, id) < 1) {
      why = robot_name(id) + " (ready, but we do not hear its " + bus::topic_name(bus::Topic::kAction, id) + ")";
    }
    if (why.empty()) continue;
    if (!missing.empty()) missing += ", ";
    missing += why;
  }
  if (missing.empty()) {
    const int controls = bus_.matched_readers(bus::Topic::kControl);
    missing = "every robot ready, but only " + std::to_string(controls) + " of the " +
              std::to_string(params_.robot_count()) + " robots read our " + bus::topic_name(bus::Topic::kControl);
  }
  if (poll_timer_ != 0) bus_.cancel_timer(poll_timer_);
  poll_timer_ = 0;
  // Tell the robots that did come that there is no run, so they do not wait for ever.
  publish_last_marker();
  fail("robots never became ready within " + std::to_string(run_.ready_timeout_ms) +
       " ms: " + missing);
}

// ---------------------------------------------------------------------------------------------
// Rounds and cycles

void WorldNode::begin_round() {
  round_++;
  const bus::Rng rng =
      schedule_.evaluation()
          ? evaluation_start_rng(run_.seed, schedule_.training_round(), schedule_.eval_index())
          : training_start_rng(run_.seed, schedule_.training_round());
  if (!start_round(params_, state_, round_, rng)) {
    publish_last_marker();
    fail("round " + std::to_string(round_) + ": " + no_room_text(params_));
    return;
  }
  record_ = RoundRecord{};
  record_.round = round_;
  record_.training_round = schedule_.training_round();
  record_.evaluation = schedule_.evaluation();
  record_.eval_index = schedule_.eval_index();
  record_.robot_count = state_.robot_count;
  for (int slot = 0; slot < state_.robot_count; ++slot) {
    record_.start[slot] = bus::RobotPose{state_.robots[slot].id, state_.robots[slot].pose};
  }
  rejects_at_round_start_ = bus_.counters().rejected_total();
  late_mask_ = 0;
  between_rounds_ = false;
  sees_ = {};
  traces_ = {};
  acted_ = 0;
  recording_ = false;
  if (recorder_) record([this] { recording_ = recorder_->begin_round(record_); });
  publish_state();
  publish_observations();
}

void WorldNode::publish_observations() {
  phase_ = state_.round_over ? Phase::kFinalAnswers : Phase::kCycle;
  expected_ = 0;
  received_ = 0;
  lost_ = 0;
  moves_ = Moves{};
  const ObservationContext context{experiment_id_, record_.evaluation,
                                   static_cast<uint8_t>(strategy_), record_.training_round,
                                   record_.evaluation ? record_.eval_index + 1 : 0};
  for (int slot = 0; slot < state_.robot_count; ++slot) {
    build_observation(params_, state_, slot, context, &obs_);
    uint16_t sees = 0;
    for (int k = 0; k < obs_.percept_count; ++k) sees |= bus::sight_bit(obs_.percepts[k].id);
    sees_[slot] = sees;
    if (recording_) record([this] { recorder_->on_observation(obs_); });
    bus_.publish(obs_);
    // Faults are decided at the receiver by a pure hash, so the world knows which robots will
    // not see this observation and does not wait for their answers.
    const bus::FaultDecision d =
        faults_any_ ? bus::decide_fault(run_.faults, bus::Topic::kObservation, bus::kWorldId,
                                        obs_.robot_id, round_, state_.cycle)
                    : bus::FaultDecision{};
    if (dead_ & (1u << slot)) continue;  // lost: nobody is there to answer
    if (d.drop || d.delay_cycles > 0) {
      summary_.observations_lost++;
    } else {
      expected_ |= 1u << slot;
    }
  }
  observations_at_ = bus_.now();
  arm_deadline();
}

void WorldNode::arm_deadline() {
  const uint64_t token = ++wait_token_;
  // Nobody to wait for: go on as soon as the bus is idle (a timer, not recursion).
  const bus::Nanos after = expected_ == 0
                               ? 0
                               : static_cast<bus::Nanos>(run_.action_deadline_ms) * bus::kMillis;
  deadline_timer_ = bus_.set_timer(after, [this, token] { on_deadline(token); });
}

void WorldNode::on_deadline(uint64_t token) {
  if (token != wait_token_) return;
  deadline_timer_ = 0;
  if (phase_ != Phase::kCycle && phase_ != Phase::kFinalAnswers) return;
  const uint32_t missing = expected_ & ~received_ & ~lost_;
  if (missing != 0) {
    bus_.counters().deadline_expired();
    summary_.deadline_expiries++;
    late_mask_ = missing;
    log_->debug("round {} cycle {}: action deadline expired, {} missing", round_, state_.cycle,
                popcount(missing));
  }
  advance();
}

void WorldNode::maybe_advance() {
  if (phase_ != Phase::kCycle && phase_ != Phase::kFinalAnswers) return;
  if ((expected_ & ~received_ & ~lost_) != 0) return;
  if (deadline_timer_ != 0) bus_.cancel_timer(deadline_timer_);
  deadline_timer_ = 0;
  wait_token_++;
  late_mask_ = 0;
  advance();
}

void WorldNode::advance() {
  const bus::Nanos waited = bus_.now() - observations_at_;
  cycle_latency_us_ = static_cast<uint32_t>(std::clamp<bus::Nanos>(waited / 1000, 0, UINT32_MAX));
  if (phase_ == Phase::kFinalAnswers) {
    end_round();
    return;
  }
  acted_ = received_;
  const uint32_t stopped = all_robots_mask() & ~received_;  // run as stop this cycle
  record_.actions_missing += static_cast<uint32_t>(popcount(stopped));
  summary_.actions_missing += static_cast<uint64_t>(popcount(stopped));
  step(params_, state_, moves_);
  summary_.cycles++;
  if (!state_.round_over && (stop_requested_ || record_.degraded)) {
    // A stop, or a lost robot, ends the round here: the robots get a final observation and a last
    // result.
    state_.round_over = true;
    state_.captured = false;
    state_.captor = 0;
    record_.stopped = stop_requested_;
  }
  publish_state();
  if (state_.round_over) {
    publish_observations();  // the final one: robots answer it after their terminal update
    return;
  }
  between_rounds_ = false;
  wait_or_go();
}

void WorldNode::wait_or_go() {
  phase_ = Phase::kBetween;
  if (paused_) return;  // resume goes on
  if (sleep_ms_ > 0) {
    const uint64_t token = ++wait_token_;
    sleep_timer_ = bus_.set_timer(static_cast<bus::Nanos>(sleep_ms_) * bus::kMillis,
                                  [this, token] {
                                    sleep_timer_ = 0;
                                    if (token == wait_token_) go_on();
                                  });
    return;
  }
  go_on();
}

void WorldNode::go_on() {
  if (phase_ != Phase::kBetween || (paused_ && !stepping_)) return;
  stepping_ = false;
  if (stop_requested_) {
    if (between_rounds_) {
      end_run_between_rounds();
    } else {
      state_.round_over = true;  // stopped between two cycles of a round
      state_.captured = false;
      state_.captor = 0;
      record_.stopped = true;
      publish_observations();
    }
    return;
  }
  if (!between_rounds_ && record_.degraded) {
    cut_round_degraded();
    return;
  }
  if (between_rounds_ && dead_ != 0) {
    // Hold until every lost robot is back (bounded): a round without one is not the experiment.
    if (rejoin_timer_ == 0) {
      log_->warn("waiting up to {} ms for {} lost robot(s) to come back", run_.rejoin_timeout_ms,
                 popcount(dead_));
      rejoin_timer_ = bus_.set_timer(static_cast<bus::Nanos>(run_.rejoin_timeout_ms) * bus::kMillis,
                                     [this] {
                                       rejoin_timer_ = 0;
                                       rejoin_timeout();
                                     });
    }
    if (rejoin_poll_timer_ == 0) poll_rejoin();
    return;
  }
  if (between_rounds_) {
    begin_round();
  } else {
    publish_observations();
  }
}

void WorldNode::cut_round_degraded() {
  state_.round_over = true;
  state_.captured = false;
  state_.captor = 0;
  publish_state();
  publish_observations();
}

void WorldNode::end_round() {
  record_.captured = state_.captured;
  record_.cycles = state_.cycle;
  record_.captor = state_.captured ? state_.captor : 0;
  record_.state_hash = state_hash(state_);
  record_.samples_rejected =
      static_cast<uint32_t>(bus_.counters().rejected_total() - rejects_at_round_start_);

  const ScheduleStep step =
      schedule_.end_round(record_.captured, record_.cycles, record_.degraded, stop_requested_);
  if (step.checkpoint) {
    const CheckpointResult& c = *step.checkpoint;
    summary_.checkpoints.push_back(c);
    log_->info("checkpoint {}: train capture rate {:.3f} (last {}), eval {:.3f} ({} rounds)", c.round,
               c.train_capture_rate, c.train_window, c.eval_capture_rate, c.eval_rounds);
  }

  bool sink_failed = false;
  if (sink_) {
    try {
      sink_->on_round(record_);
    } catch (const std::exception& e) {
      // Results that cannot be kept (a full disk): end the run now, not after all the training.
      log_->error("round sink failed: {}", e.what());
      summary_.error = std::string("round sink: ") + e.what();
      sink_failed = true;
    }
  }
  if (recording_) record([this] { recorder_->end_round(record_); });
  recording_ = false;
  // A recording that failed just now has set stop_requested_: this is the last round then, too.
  const bool last = stop_requested_ || sink_failed || step.last;
  bus::RoundResult result;
  result.experiment_id = experiment_id_;
  result.round = round_;
  result.captured = record_.captured;
  result.cycles = record_.cycles;
  result.captor = record_.captor;
  result.state_hash = record_.state_hash;
  result.evaluation = record_.evaluation;
  result.last = last;
  bus_.publish(result);
  if (last) last_result_ = result;
  log_->debug("round {} {}: {} after {} cycles", round_, record_.evaluation ? "(eval)" : "",
              record_.captured ? "captured" : "escaped", record_.cycles);

  if (last) {
    summary_.stopped = stop_requested_;
    goodbye();
    return;
  }
  if (record_.degraded) log_->warn("round {} degraded: a robot was lost; it is played again", round_);
  between_rounds_ = true;
  wait_or_go();
}

void WorldNode::end_run_between_rounds() {
  summary_.stopped = stop_requested_;
  publish_last_marker();
  goodbye();
}

void WorldNode::publish_last_marker() {
  // A result for a round that was never played (cycles 0): robots see a new round number with
  // last=true, save and say bye.
  bus::RoundResult result;
  result.experiment_id = experiment_id_;
  result.round = round_ + 1;
  result.last = true;
  bus_.publish(result);
  last_result_ = result;
}

bool WorldNode::all_said_bye() const {
  // A robot that never said ready has no bye to say (a stop before every robot joined): waiting
  // for it kept a stopped world up for run.ready_timeout_ms.
  const uint32_t expected = all_robots_mask() & ready_;
  return ((bye_ | dead_) & expected) == expected;
}

void WorldNode::goodbye() {
  phase_ = Phase::kGoodbye;
  goodbye_at_ = bus_.now();
  if ((bye_ | dead_) == all_robots_mask()) {
    finish();
    return;
  }
  timeout_timer_ = bus_.set_timer(static_cast<bus::Nanos>(run_.ready_timeout_ms) * bus::kMillis,
                                  [this] {
                                    timeout_timer_ = 0;
                                    if (phase_ != Phase::kGoodbye) return;
                                    log_->warn("not every robot said bye within {} ms",
                                               run_.ready_timeout_ms);
                                    finish();
                                  });
  schedule_resend();
}

void WorldNode::schedule_resend() {
  resend_timer_ = bus_.set_timer(kLastResultResend, [this] {
    resend_timer_ = 0;
    if (phase_ != Phase::kGoodbye || !last_result_.last) return;
    // Only robots that never said ready are missing (a stop before every robot joined): they had
    // no part in the run, so after a short grace to hear the last result the world leaves, rather
    // than waiting run.ready_timeout_ms for byes that will not come.
    if (all_said_bye() && bus_.now() - goodbye_at_ >= kNeverReadyGrace) {
      log_->info("robots that never said ready are not waited for");
      finish();
      return;
    }
    bus_.publish(last_result_);  // robots that said bye ignore it; one still waiting says bye now
    schedule_resend();
  });
}

void WorldNode::publish_state() {
  // Volatile and best effort: a viewer that joins later gets the next one, so while nobody reads,
  // neither the state's hash nor its copy of every trace is worth making.
  if (bus_.matched_readers(bus::Topic::kState, bus::kWorldId) == 0) return;
  bus::WorldState& m = state_msg_;
  m.experiment_id = experiment_id_;
  m.round = round_;
  m.cycle = state_.cycle;
  m.robot_count = static_cast<uint8_t>(state_.robot_count);
  for (int slot = 0; slot < state_.robot_count; ++slot) {
    m.robots[slot] = bus::RobotPose{state_.robots[slot].id, state_.robots[slot].pose};
  }
  m.rounds_done = schedule_.train_stats().rounds;
  m.captures = schedule_.train_stats().captures;
  m.last_capture_cycles = schedule_.train_stats().last_capture_cycles;
  m.sleep_ms = sleep_ms_;
  m.paused = paused_;
  m.escapee_strategy = static_cast<uint8_t>(strategy_);
  m.state_hash = state_hash(state_);
  m.sees = sees_;
  m.traces = traces_;
  m.acted = acted_;
  m.cycle_latency_us = cycle_latency_us_;
  bus_.publish(m);
}


void WorldNode::fail(const std::string& message) {
  log_->error("{}", message);
  summary_.error = message;
  finish();
}

void WorldNode::finish() {
  if (phase_ == Phase::kFinished) return;
  for (bus::TimerId* t : {&poll_timer_, &timeout_timer_, &deadline_timer_, &sleep_timer_, &rejoin_poll_timer_,
                          &rejoin_timer_, &resend_timer_}) {
    if (*t != 0) bus_.cancel_timer(*t);
    *t = 0;
  }
  wait_token_++;
  phase_ = Phase::kFinished;
  // The round counts live in the schedule; the summary takes them once, at the end.
  summary_.training_rounds = schedule_.train_stats().rounds;
  summary_.training_captures = schedule_.train_stats().captures;
  summary_.capture_rate = schedule_.train_stats().capture_rate();
  summary_.eval_rounds = schedule_.eval_rounds();
  summary_.eval_captures = schedule_.eval_captures();
  summary_.degraded_rounds = schedule_.degraded_rounds();
  const bus::Counters& counters = bus_.counters();
  for (int r = 0; r < bus::kRejectCount; ++r) {
    summary_.rejects[r] = counters.rejected(static_cast<bus::Reject>(r));
  }
  summary_.links = counters.links();
  // A sample of a rogue or broken participant was seen: whatever it did or did not change, this
  // run is no evidence that its config and seed give its results.
  summary_.hostile_rejects = counters.hostile_total();
  for (const RobotReport& r : summary_.robots) {
    for (const bus::LinkCounters& l : r.links) summary_.hostile_rejects += l.rejected;
  }
  bool deterministic = summary_.deadline_expiries == 0 && summary_.losses.empty() && summary_.hostile_rejects == 0 &&
                       summary_.strategy_changes == 0 && !summary_.human_steered;
  for (const RobotReport& r : summary_.robots) deterministic = deterministic && r.deadline_expiries == 0;
  summary_.deterministic = deterministic;
  log_->info("run over: {} training rounds, capture rate {:.3f}{}", summary_.training_rounds,
             summary_.capture_rate, summary_.error.empty() ? "" : " (error)");
  if (sink_) {
    try {
      sink_->on_finished(summary_);
    } catch (const std::exception& e) {
      log_->error("writing the results failed: {}", e.what());
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Incoming samples

void WorldNode::on_status(const bus::RobotStatus& status) {
  if (phase_ == Phase::kFinished || phase_ == Phase::kIdle) return;
  const int32_t sender = status.robot_id;
  if (status.experiment_id != experiment_id_) {
    bus_.counters().reject(bus::Topic::kStatus, sender, bus::Reject::kWrongExperiment);
    return;
  }
  const int slot = slot_of(sender, params_.chasers);
  if (slot < 0) {
    bus_.counters().reject(bus::Topic::kStatus, sender, bus::Reject::kWrongSender);
    return;
  }
  if (const auto why = bus::check_content(status)) {
    bus_.counters().reject(bus::Topic::kStatus, sender, *why);
    return;
  }
  const uint32_t bit = 1u << slot;
  const bus::Origin from = bus_.origin();
  if (!ready_from_[slot].known() || (dead_ & bit)) {
    if (status.kind == bus::StatusKind::kReady) ready_from_[slot] = from;
  } else if ((unconfirmed_ & bit) && status.kind == bus::StatusKind::kReady && !from.same_participant(ready_from_[slot])) {
    // Taken back when its restarted process's writers matched, before that process said ready:
    // the lost participant has not acted since, so the one saying ready is the robot now.
    ready_from_[slot] = from;
    unconfirmed_ &= ~bit;
    log_->info("{}: its restarted process said ready; trusted from now on", robot_name(sender));
  } else if (!from.same_participant(ready_from_[slot])) {
    // Another participant speaks as this live robot: a rogue, or the robot restarted before its
    // old lease ran out (then robot_lost() takes it over).
    if (status.kind == bus::StatusKind::kReady) ready_claim_[slot] = from;
    bus_.counters().reject(bus::Topic::kStatus, sender, bus::Reject::kWrongWriter);
    log_->warn("{}: a second participant said {} as it; ignored while the first is alive",
               robot_name(sender), status.kind == bus::StatusKind::kReady ? "ready" : "its status");
    return;
  }
  RobotReport& report = summary_.robots[slot];
  report.rounds_trained = status.rounds_trained;
  switch (status.kind) {
    case bus::StatusKind::kReady:
      ready_ |= bit;
      report.ready = true;
      if (dead_ & bit) {
        revive(slot);  // a restarted process; back once its observation reader matched
        if (phase_ == Phase::kHandshake) dead_ &= ~bit;
      }
      if (phase_ == Phase::kHandshake && handshake_complete()) end_handshake();
      break;
    case bus::StatusKind::kBye:
      if (bye_ & bit) {
        bus_.counters().reject(bus::Topic::kStatus, sender, bus::Reject::kDuplicate);
        return;
      }
      bye_ |= bit;
      report.said_bye = true;
      report.bye = status;
      report.deadline_expiries = status.deadline_expiries;
      report.links.assign(status.links.begin(), status.links.begin() + status.link_count);
      if (phase_ == Phase::kGoodbye && (bye_ | dead_) == all_robots_mask()) finish();
      break;
    case bus::StatusKind::kSaveFailed:
      report.save_failures++;
      log_->warn("chaser {} could not save its Q-table (its log says why)", status.robot_id);
      break;
    case bus::StatusKind::kSaving:
    case bus::StatusKind::kSaved:
      break;
  }
}

void WorldNode::on_action(int32_t topic_id, const bus::Action& a) {
  if (phase_ == Phase::kFinished || phase_ == Phase::kIdle) return;
  bus::Counters& counters = bus_.counters();
  const bus::Topic topic = bus::Topic::kAction;
  if (a.experiment_id != experiment_id_) {
    counters.reject(topic, topic_id, bus::Reject::kWrongExperiment);
    return;
  }
  if (a.robot_id != topic_id) {
    counters.reject(topic, topic_id, bus::Reject::kWrongSender);
    return;
  }
  if (const auto why = bus::check_content(a)) {
    counters.reject(topic, topic_id, *why);
    return;
  }
  const int slot = slot_of(topic_id, params_.chasers);
  const uint32_t bit = 1u << slot;
  const bool collecting = phase_ == Phase::kCycle || phase_ == Phase::kFinalAnswers;
  if (a.round < round_) {
    counters.reject(topic, topic_id, bus::Reject::kStaleRound);
    return;
  }
  if (a.round > round_ || a.cycle > state_.cycle || (!collecting && a.cycle == state_.cycle)) {
    // An answer to an observation not yet sent. Between cycles, an answer for the cycle just
    // stepped has cycle == state_.cycle - 1 and lands below as stale or late.
    counters.reject(topic, topic_id, bus::Reject::kFutureCycle);
    return;
  }
  if (a.cycle < state_.cycle) {
    const bool late = a.cycle + 1 == state_.cycle && (late_mask_ & bit);
    counters.reject(topic, topic_id, late ? bus::Reject::kLate : bus::Reject::kStaleCycle);
    return;
  }
  if (!bus_.origin().same_participant(ready_from_[slot])) {
    // Not the process that said ready as this robot: a rogue answering first must not steer it.
    counters.reject(topic, topic_id, bus::Reject::kWrongWriter);
    return;
  }
  if (received_ & bit) {
    counters.reject(topic, topic_id, bus::Reject::kDuplicate);
    return;
  }
  unconfirmed_ &= ~bit;  // the trusted participant acts: it is the one that came back
  if (ready_claim_[slot].known()) send_away(slot);
  received_ |= bit;
  moves_[slot] = RobotMove{a.move, a.turn};
  traces_[slot] = a.trace;
  if (recording_) record([this, &a] { recorder_->on_action(a); });
  maybe_advance();
}

// A second process said ready as this robot, and the first still acts: not the first's restart (a
// restarted robot's old process is silent), but the same --id started twice, on another machine or
// with another Q-table folder. It would play the whole run ignored, slowing it, and end saying it
// had trained; told to leave, it exits naming the cause. The first stays.
void WorldNode::send_away(int slot) {
  bus::Control leave;
  leave.experiment_id = experiment_id_;
  leave.sender = bus::kWorldId;
  leave.sequence = ++relay_sequence_;
  leave.command = bus::Command::kLeave;
  leave.robot = id_of(slot);
  leave.keep = ready_from_[slot].bytes;
  bus_.publish(leave);
  ready_claim_[slot] = bus::Origin{};
  leaving_until_[static_cast<std::size_t>(slot)] = bus_.now() + kLeaveGrace;
  summary_.robots[slot].duplicates_sent_away++;
  log_->warn("{}: a second process said ready as it while the first acts: told it to leave", robot_name(id_of(slot)));
}

void WorldNode::on_lost(const bus::Lost& lost) {
  if (lost.topic != bus::Topic::kAction) return;
  if (phase_ != Phase::kCycle && phase_ != Phase::kFinalAnswers) return;
  if (lost.round != round_ || lost.cycle != state_.cycle) return;
  const int slot = slot_of(lost.sender, params_.chasers);
  if (slot < 0) return;
  lost_ |= 1u << slot;
  maybe_advance();
}

void WorldNode::on_liveliness(const bus::Liveliness& change) {
  if (change.topic != bus::Topic::kAction) return;
  const int slot = slot_of(change.robot_id, params_.chasers);
  if (slot < 0 || phase_ == Phase::kIdle || phase_ == Phase::kFinished) return;
  const uint32_t bit = 1u << slot;
  if (change.alive) {
    if (!(dead_ & bit) || (revived_ & bit)) return;
    revive(slot);
    log_->info("{}: its action writer is alive again", robot_name(change.robot_id));
    return;
  }
  if (leaving_until_[static_cast<std::size_t>(slot)] > bus_.now()) {
    // The process told to leave is gone, with its action writer. Only if no writer is left was
    // the robot lost at the same time.
    leaving_until_[static_cast<std::size_t>(slot)] = 0;
    if (bus_.matched_writers(bus::Topic::kAction, change.robot_id) >= 1) {
      log_->info("{}: the second process is gone; the first plays on", robot_name(change.robot_id));
      return;
    }
  }
  if (phase_ == Phase::kGoodbye) {
    // Gone after the last round (a bye lost with it, or none): no bye will come.
    dead_ |= bit;
    if ((bye_ | dead_) == all_robots_mask()) finish();
    return;
  }
  robot_lost(slot);
}

void WorldNode::robot_lost(int slot) {
  const uint32_t bit = 1u << slot;
  if (dead_ & bit) return;
  const int32_t id = id_of(slot);
  RobotLoss loss;
  loss.id = id;
  loss.round = round_;
  loss.cycle = state_.cycle;
  loss.lost_at_s = static_cast<double>(bus_.now() - started_at_) / 1e9;
  summary_.losses.push_back(loss);
  if (run_.on_robot_lost == "ignore") {
    log_->warn("{} lost at round {} cycle {} (run.on_robot_lost = ignore: waiting out deadlines)",
               robot_name(id), round_, state_.cycle);
    return;
  }
  log_->warn("{} lost at round {} cycle {}: no liveliness within the lease", robot_name(id), round_,
             state_.cycle);
  dead_ |= bit;
  revived_ &= ~bit;
  unconfirmed_ &= ~bit;
  ready_ &= ~bit;
  if (ready_claim_[slot].known()) {
    // The process that said ready while this one was alive is its restart: trust it from now on.
    ready_from_[slot] = ready_claim_[slot];
    ready_claim_[slot] = bus::Origin{};
  }
  if (run_.on_robot_lost == "stop" && !stop_requested_) {
    stop_requested_ = true;
    if (summary_.error.empty()) {
      summary_.error = robot_name(id) + " lost at round " + std::to_string(round_) +
                       " (run.on_robot_lost = stop)";
      log_->error("{}", summary_.error);
    }
  }
  switch (phase_) {
    case Phase::kCycle:
      record_.degraded = true;
      lost_ |= bit;
      maybe_advance();
      break;
    case Phase::kFinalAnswers:
      lost_ |= bit;  // the round is decided; only its answer is missing
      maybe_advance();
      break;
    case Phase::kBetween:
      if (!between_rounds_) record_.degraded = true;  // go_on() cuts the round
      if (stop_requested_ && !paused_ && sleep_timer_ == 0) go_on();
      break;
    default:
      break;  // hand-shake: it is simply not ready
  }
}

void WorldNode::revive(int slot) {
  const uint32_t bit = 1u << slot;
  revived_ |= bit;
  revived_at_[static_cast<std::size_t>(slot)] = bus_.now();
  match_told_ &= ~bit;
}

void WorldNode::poll_rejoin() {
  rejoin_poll_timer_ = 0;
  if (phase_ != Phase::kBetween || !between_rounds_) return;
  for (int slot = 0; slot < params_.robot_count(); ++slot) {
    const uint32_t bit = 1u << slot;
    if (!(dead_ & bit) || !(revived_ & bit)) continue;
    const int readers = bus_.matched_readers(bus::Topic::kObservation, id_of(slot));
    const int writers = bus_.matched_writers(bus::Topic::kAction, id_of(slot));
    if (readers < 1 || writers < 1) {
      // Say once which half of the match is missing, when it lasts kHalfMatchedWarn: over DDS a
      // robot whose participant was dropped on one side only can stay half matched
      // (docs/failures.md).
      const bus::Nanos waited = bus_.now() - revived_at_[static_cast<std::size_t>(slot)];
      if (!(match_told_ & bit) && waited > kHalfMatchedWarn) {
        match_told_ |= bit;
        log_->warn("{}: alive again {} ms ago, but {} reader(s) of our pursuit/obs/{} and {} writer(s) of its "
                   "pursuit/action/{} matched",
                   robot_name(id_of(slot)), waited / bus::kMillis, readers, id_of(slot), writers, id_of(slot));
      }
      continue;
    }
    dead_ &= ~bit;
    revived_ &= ~bit;
    if (!(ready_ & bit)) unconfirmed_ |= bit;  // back on its writers alone: no ready since the loss
    ready_ |= bit;
    for (auto it = summary_.losses.rbegin(); it != summary_.losses.rend(); ++it) {
      if (it->id == id_of(slot) && it->back_at_s < 0) {
        it->back_at_s = static_cast<double>(bus_.now() - started_at_) / 1e9;
        log_->info("{} is back after {:.1f} s", robot_name(it->id), it->back_at_s - it->lost_at_s);
        break;
      }
    }
  }
  if (dead_ == 0) {
    if (rejoin_timer_ != 0) bus_.cancel_timer(rejoin_timer_);
    rejoin_timer_ = 0;
    go_on();
    return;
  }
  rejoin_poll_timer_ = bus_.set_timer(kReadyPoll, [this] { poll_rejoin(); });
}

void WorldNode::rejoin_timeout() {
  if (phase_ != Phase::kBetween || dead_ == 0) return;
  std::string who;
  for (int slot = 0; slot < params_.robot_count(); ++slot) {
    if (!(dead_ & (1u << slot))) continue;
    if (!who.empty()) who += ", ";
    who += robot_name(id_of(slot));
  }
  const std::string message = who + " lost and not back within " + std::to_string(run_.rejoin_timeout_ms) +
                              " ms (run.rejoin_timeout_ms): stopped, results kept";
  log_->error("{}", message);
  if (summary_.error.empty()) summary_.error = message;
  if (rejoin_poll_timer_ != 0) bus_.cancel_timer(rejoin_poll_timer_);
  rejoin_poll_timer_ = 0;
  stop_requested_ = true;
  paused_ = false;
  go_on();
}

void WorldNode::request_stop() {
  bus::Control stop;
  stop.experiment_id = experiment_id_;
  stop.sender = bus::kFirstToolId;
  stop.command = bus::Command::kStop;
  on_control(stop);
}

bool WorldNode::repeated_control(const bus::Origin& from, const bus::Control& c) {
  if (!from.known()) return false;
  for (auto& [origin, sequence] : control_seen_) {
    if (origin != from) continue;
    if (sequence == c.sequence) return true;
    sequence = c.sequence;
    return false;
  }
  constexpr std::size_t kControllers = 32;
  if (control_seen_.size() == kControllers) control_seen_.erase(control_seen_.begin());
  control_seen_.emplace_back(from, c.sequence);
  return false;
}

void WorldNode::on_control(const bus::Control& c) {
  if (phase_ == Phase::kFinished || phase_ == Phase::kIdle) return;
  if (c.sender == bus::kWorldId) return;  // our own relay coming back
  // Id 0 matches nothing: one control must never stop every experiment on the domain
  // (`pursuit ctl` without --experiment learns the id first).
  if (c.experiment_id != experiment_id_) {
    bus_.counters().reject(bus::Topic::kControl, c.sender, bus::Reject::kWrongExperiment);
    summary_.controls_ignored++;
    return;
  }
  if (const auto why = bus::check_content(c)) {
    bus_.counters().reject(bus::Topic::kControl, c.sender, *why);
    summary_.controls_ignored++;
    return;
  }
  if (repeated_control(bus_.origin(), c)) return;
  switch (c.command) {
    case bus::Command::kRun:
    case bus::Command::kResume:
      if (paused_) {
        paused_ = false;
        log_->info("resumed");
        publish_state();
        if (phase_ == Phase::kBetween && sleep_timer_ == 0) go_on();
      }
      return;
    case bus::Command::kPause:
      if (!paused_) {
        paused_ = true;
        log_->info("paused");
      }
      publish_state();  // confirms the pause, also to a second ctl pause of a world already paused
      return;
    case bus::Command::kStep:
      // One cycle while paused: it runs as any other, and wait_or_go() then holds again. A cycle
      // already in flight, or a run that is not paused, makes the step a no-op.
      if (paused_ && phase_ == Phase::kBetween) {
        stepping_ = true;
        log_->debug("step: one cycle");
        if (sleep_timer_ == 0) go_on();  // else the pacing timer goes on
      }
      return;
    case bus::Command::kStop:
      if (stop_requested_) return;
      stop_requested_ = true;
      log_->info("stop requested: ending after the current cycle");
      if (phase_ == Phase::kHandshake) {
        if (poll_timer_ != 0) bus_.cancel_timer(poll_timer_);
        if (timeout_timer_ != 0) bus_.cancel_timer(timeout_timer_);
        poll_timer_ = 0;
        timeout_timer_ = 0;
        end_run_between_rounds();
      } else if (phase_ == Phase::kBetween) {
        // Nothing in flight: end now, even if paused or pacing.
        paused_ = false;
        if (sleep_timer_ != 0) bus_.cancel_timer(sleep_timer_);
        sleep_timer_ = 0;
        go_on();
      }
      return;
    case bus::Command::kSave: {
      bus::Control relay;
      relay.experiment_id = experiment_id_;
      relay.sender = bus::kWorldId;
      relay.sequence = ++relay_sequence_;
      relay.command = bus::Command::kSave;
      bus_.publish(relay);
      return;
    }
    case bus::Command::kEscapeeStrategy:
      if (static_cast<uint8_t>(c.strategy) > static_cast<uint8_t>(bus::EscapeeStrategy::kHuman)) {
        break;
      }
      // The round a change lands in depends on when it came: the run is no longer its config and
      // seed's (a human's keys, the more so).
      if (c.strategy != strategy_) summary_.strategy_changes++;
      if (c.strategy == bus::EscapeeStrategy::kHuman) summary_.human_steered = true;
      strategy_ = c.strategy;
      log_->info("escapee strategy: {}", escapee_strategy_name(strategy_));
      publish_state();  // confirms the change to viewers, even while paused
      return;
    case bus::Command::kSleepTime:
      if (c.sleep_ms > 60'000) break;
      sleep_ms_ = c.sleep_ms;
      publish_state();
      return;
    case bus::Command::kLeave:
      break;  // the world's own word to robots: from anyone else, refused as out of range
  }
  bus_.counters().reject(bus::Topic::kControl, c.sender, bus::Reject::kOutOfRange);
  summary_.controls_ignored++;
}

}  // namespace pursuit::world
