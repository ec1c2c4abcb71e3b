#include "agents/escapee_node.hpp"

#include <cmath>
#include <exception>

#include <spdlog/spdlog.h>

#include "bus/sample_checks.hpp"

namespace pursuit::agents {

namespace {

std::shared_ptr<spdlog::logger> escapee_logger() {
  if (auto existing = spdlog::get("escapee")) return existing;
  return spdlog::default_logger()->clone("escapee");
}


}  // namespace

EscapeeNode::EscapeeNode(bus::Bus& bus, const EscapeeParams& params, uint64_t experiment_id,
                         uint64_t seed)
    : bus_(bus),
      params_(params),
      arena_(params.arena_width, params.arena_height),
      experiment_id_(experiment_id),
      log_(escapee_logger()),
      back_(params, seed),
      random_(params, seed),
      human_(params) {
  error_ = params_.check();
  if (error_.empty() && bus_.self() != bus::kEscapeeId) {
    error_ = "escapee node needs a bus whose self() is " + std::to_string(bus::kEscapeeId) +
             ", got " + std::to_string(bus_.self());
  }
  if (!error_.empty()) log_->error("{}", error_);
  strategy_ = params_.strategy_kind();
}

EscapeeNode::~EscapeeNode() {
  if (poll_timer_ != 0) bus_.cancel_timer(poll_timer_);
  if (!started_) return;
  // Handlers hold `this`: replace them with no-ops (the Bus has no unsubscribe).
  bus_.subscribe(bus::kEscapeeId, bus::Handler<bus::Observation>([](const bus::Observation&) {}));
  bus_.subscribe(bus::Handler<bus::RoundResult>([](const bus::RoundResult&) {}));
  bus_.subscribe(bus::Handler<bus::Control>([](const bus::Control&) {}));
  bus_.subscribe(bus::Handler<bus::HumanInput>([](const bus::HumanInput&) {}));
  bus_.on_liveliness([](const bus::Liveliness&) {});
}

void EscapeeNode::start() {
  if (started_ || !error_.empty()) return;
  started_ = true;
  // Nothing may escape a handler (bus::guarded). A failing observation or round ends the escapee
  // with the error; a failing control or key press is only logged.
  const bus::HandlerFailed end_with = [this](const std::string& why) {
    error_ = why;
    log_->error("{}", error_);
  };
  const bus::HandlerFailed log_only = [this](const std::string& why) { log_->error("{}", why); };
  bus_.subscribe(bus::kEscapeeId, bus::Handler<bus::Observation>([this, end_with](const bus::Observation& m) {
    bus::guarded(end_with, "observation", [&] { on_observation(m); });
  }));
  bus_.subscribe(bus::Handler<bus::RoundResult>([this, end_with](const bus::RoundResult& m) {
    bus::guarded(end_with, "round", [&] { on_round(m); });
  }));
  bus_.subscribe(bus::Handler<bus::Control>([this, log_only](const bus::Control& m) {
    bus::guarded(log_only, "control", [&] { on_control(m); });
  }));
  bus_.subscribe(bus::Handler<bus::HumanInput>([this, log_only](const bus::HumanInput& m) {
    bus::guarded(log_only, "human input", [&] { on_human(m); });
  }));
  bus_.on_liveliness(bus::Handler<bus::Liveliness>([this](const bus::Liveliness& m) {
    // The world crashed or froze: end with a clear line instead of waiting for ever.
    if (finished_ || m.alive || m.topic != bus::Topic::kObservation || m.robot_id != bus::kEscapeeId) return;
    error_ = "the world was lost (no liveliness on " + bus::topic_name(bus::Topic::kObservation, bus::kEscapeeId) +
             " within bus.liveliness_ms)";
    finished_ = true;
    log_->error("{}", error_);
  }));
  poll_ready();
}

void EscapeeNode::poll_ready() {
  poll_timer_ = 0;
  if (ready_ || finished_) return;
  // Announce only once the world reads both our actions and our status and we know the writer of
  // our observations: a reliable sample published before both ends matched would be lost, and the
  // world would wait forever.
  if (bus_.matched_writers(bus::Topic::kObservation, bus::kEscapeeId) >= 1 &&
      bus_.matched_readers(bus::Topic::kAction, bus::kEscapeeId) >= 1 &&
      bus_.matched_readers(bus::Topic::kStatus) >= 1) {
    bus::RobotStatus status;
    status.experiment_id = experiment_id_;
    status.robot_id = bus::kEscapeeId;
    status.kind = bus::StatusKind::kReady;
    bus_.publish(status);
    ready_ = true;
    log_->info("ready (initial strategy {})", escapee_strategy_name(strategy_));
    return;
  }
  poll_timer_ = bus_.set_timer(static_cast<bus::Nanos>(params_.ready_poll_ms) * bus::kMillis,
                               [this] { poll_ready(); });
}

bool EscapeeNode::accept(const bus::Observation& obs) {
  const auto reject = [this](bus::Reject why) {
    bus_.counters().reject(bus::Topic::kObservation, bus::kWorldId, why);
    log_->debug("observation rejected: {}", bus::reject_name(why));
    return false;
  };
  if (obs.experiment_id != experiment_id_) return reject(bus::Reject::kWrongExperiment);
  if (obs.robot_id != bus::kEscapeeId) return reject(bus::Reject::kWrongSender);
  if (const auto why = bus::check_content(obs, arena_)) {
    return reject(*why);
  }
  if (!from_world()) return reject(bus::Reject::kWrongWriter);
  if (answered_any_) {
    if (obs.round < last_round_) return reject(bus::Reject::kStaleRound);
    if (obs.round == last_round_) {
      if (last_over_) {
        // The round is over: its final observation again is a duplicate, anything else is stale.
        const bool same = obs.round_over && obs.cycle == last_cycle_;
        return reject(same ? bus::Reject::kDuplicate : bus::Reject::kStaleRound);
      }
      if (obs.cycle < last_cycle_) return reject(bus::Reject::kStaleCycle);
      // The final observation may carry the last cycle's number; a plain one may not repeat.
      if (obs.cycle == last_cycle_ && !obs.round_over) return reject(bus::Reject::kDuplicate);
    }
  }
  if (!world_.known()) world_ = bus_.origin();  // in one process: the first observation's writer
  return true;
}

bool EscapeeNode::from_world() const { return !world_.known() || bus_.origin().same_participant(world_); }

EscapeeStrategy& EscapeeNode::strategy_for(bus::EscapeeStrategy kind, const bus::Observation& obs) {
  const uint32_t round = obs.round;
  EscapeeStrategy* chosen = &back_;
  if (kind == bus::EscapeeStrategy::kRandom) chosen = &random_;
  if (kind == bus::EscapeeStrategy::kHuman) chosen = &human_;
  // Reset lazily, on the strategy's first use in a round: a strategy switched to mid-round then
  // draws from the same round stream it would have drawn from had it run from the start.
  const auto slot = static_cast<std::size_t>(kind);
  if (reset_for_round_[slot] != round) {
    chosen->reset_round(bus::stream_round(obs));
    reset_for_round_[slot] = round;
  }
  if (kind != strategy_) {
    log_->debug("round {}: strategy {} -> {}", round, escapee_strategy_name(strategy_),
                escapee_strategy_name(kind));
  }
  strategy_ = kind;
  return *chosen;
}

void EscapeeNode::on_observation(const bus::Observation& obs) {
  if (finished_ || !accept(obs)) return;
  answered_any_ = true;
  last_round_ = obs.round;
  last_cycle_ = obs.cycle;
  last_over_ = obs.round_over;

  bus::Action action;
  if (obs.round_over) {
    action.move = bus::Move::kStop;
    rounds_done_++;
  } else {
    const auto kind = static_cast<bus::EscapeeStrategy>(obs.escapee_strategy);
    action = strategy_for(kind, obs).decide(obs);
    if (kind != bus::EscapeeStrategy::kHuman) human_.skip_cycle();
  }
  action.experiment_id = experiment_id_;
  action.round = obs.round;
  action.cycle = obs.cycle;
  action.robot_id = bus::kEscapeeId;
  bus_.publish(action);
  actions_sent_++;
}

void EscapeeNode::on_round(const bus::RoundResult& result) {
  if (finished_) return;  // said bye: the world re-sends its last result for robots that missed it
  if (result.experiment_id != experiment_id_) {
    bus_.counters().reject(bus::Topic::kRound, bus::kWorldId, bus::Reject::kWrongExperiment);
    return;
  }
  if (result.round == 0) {
    bus_.counters().reject(bus::Topic::kRound, bus::kWorldId, bus::Reject::kOutOfRange);
    return;
  }
  if (!from_world()) {
    // Only the world ends rounds: a forged last result would make the escapee say bye.
    bus_.counters().reject(bus::Topic::kRound, bus::kWorldId, bus::Reject::kWrongWriter);
    return;
  }
  if (!world_.known()) world_ = bus_.origin();
  if (result.round < last_result_round_) {
    bus_.counters().reject(bus::Topic::kRound, bus::kWorldId, bus::Reject::kStaleRound);
    return;
  }
  if (result.round == last_result_round_) {
    bus_.counters().reject(bus::Topic::kRound, bus::kWorldId, bus::Reject::kDuplicate);
    return;
  }
  last_result_round_ = result.round;
  log_->debug("round {} over: {} after {} cycles", result.round,
              result.captured ? "captured" : "escaped", result.cycles);
  if (result.last) say_bye();
}

void EscapeeNode::on_control(const bus::Control& control) {
  if (control.experiment_id != experiment_id_) {
    bus_.counters().reject(bus::Topic::kControl, control.sender, bus::Reject::kWrongExperiment);
    return;
  }
  if (const auto why = bus::check_content(control)) {
    bus_.counters().reject(bus::Topic::kControl, control.sender, *why);
    return;
  }
  if (control.command == bus::Command::kLeave) {
    if (control.sender != bus::kWorldId || !from_world()) {
      bus_.counters().reject(bus::Topic::kControl, control.sender, bus::Reject::kWrongWriter);
      return;
    }
    if (!bus::told_to_leave(control, bus::kEscapeeId, bus_.own_origin())) return;
    error_ = "escapee: the world has another process as the escapee (the first to say ready) and told this one "
             "to leave: start one escapee per experiment";
    finished_ = true;
    if (poll_timer_ != 0) bus_.cancel_timer(poll_timer_);
    poll_timer_ = 0;
    log_->error("{}", error_);
    return;
  }
  // Nothing to do here: the world applies strategy switches through Observation.escapee_strategy
  // (so every process sees the switch at the same cycle), pauses by withholding observations, and
  // ends the run with RoundResult.last. The escapee has no Q-table to save.
  if (control.command == bus::Command::kEscapeeStrategy) {
    log_->debug("strategy {} requested; applied when the world's observations carry it",
                escapee_strategy_name(control.strategy));
  }
}

void EscapeeNode::on_human(const bus::HumanInput& input) {
  if (input.experiment_id != experiment_id_) {  // 0 matches none: pursuit human and the view join first
    bus_.counters().reject(bus::Topic::kHuman, bus::kFirstToolId, bus::Reject::kWrongExperiment);
    return;
  }
  if (const auto why = bus::check_content(input)) {
    bus_.counters().reject(bus::Topic::kHuman, bus::kFirstToolId, *why);
    return;
  }
  if (!human_.on_input(input)) {
    bus_.counters().reject(bus::Topic::kHuman, bus::kFirstToolId, bus::Reject::kStaleCycle);
  }
}

void EscapeeNode::say_bye() {
  if (finished_) return;
  if (poll_timer_ != 0) {
    bus_.cancel_timer(poll_timer_);
    poll_timer_ = 0;
  }
  bus::RobotStatus status;
  status.experiment_id = experiment_id_;
  status.robot_id = bus::kEscapeeId;
  status.kind = bus::StatusKind::kBye;
  bus_.counters().fill(&status);
  bus_.publish(status);
  finished_ = true;
  log_->info("bye after {} rounds, {} actions, {} samples rejected", rounds_done_, actions_sent_,
             bus_.counters().rejected_total());
}

}  // namespace pursuit::agents
