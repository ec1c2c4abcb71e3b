#include "bus/dds/convert.hpp"

#include <cmath>

namespace pursuit::bus {
namespace {

// The IDL repeats the bounds as numbers; a change on one side only must not compile.
static_assert(wire::kMaxChasers == kMaxChasers);
static_assert(wire::kMaxRobots == kMaxRobots);
static_assert(wire::kMaxPercepts == kMaxPercepts);
static_assert(wire::kMaxLinkCounters == kMaxLinkCounters);
static_assert(wire::kMaxConfigText == static_cast<long>(kMaxConfigText));
static_assert(std::tuple_size<decltype(Observation::percepts)>::value == kMaxPercepts);

// The one thing conversion rejects: a count beyond the array the message struct holds (the IDL's
// sequences are bounded by the same numbers, so only a changed IDL or a hand-made sample gets
// here). Everything else is copied as it is: whether the content is usable is decided once, by
// the receiver, with bus/sample_checks.hpp, on every bus alike.
class Checker {
 public:
  int count(uint8_t v, int bound) {
    if (v > bound) {
      reason_ = Reject::kOversized;
      return 0;
    }
    return v;
  }
  std::optional<Reject> verdict() const { return reason_; }

 private:
  std::optional<Reject> reason_;
};

template <class E>
uint8_t u8(E e) {
  return static_cast<uint8_t>(e);
}

void pose_to_wire(const Pose& in, wire::GlobalPose* out) {
  out->x(in.x);
  out->y(in.y);
  out->heading(in.heading);
}

Pose pose_from_wire(const wire::GlobalPose& in) {
  return Pose{in.x(), in.y(), in.heading()};
}

}  // namespace

std::string to_wire(const Experiment& in, wire::Experiment* out) {
  if (in.config_text.size() > kMaxConfigText) {
    return "experiment config text has " + std::to_string(in.config_text.size()) +
           " bytes, more than the wire bound of " + std::to_string(kMaxConfigText);
  }
  out->experiment_id(in.experiment_id);
  out->config_text() = in.config_text;
  return "";
}

void to_wire(const RobotStatus& in, wire::RobotStatus* out) {
  out->experiment_id(in.experiment_id);
  out->robot_id(in.robot_id);
  out->kind(u8(in.kind));
  out->rounds_trained(in.rounds_trained);
  out->deadline_expiries(in.deadline_expiries);
  out->link_count(in.link_count);
  for (int i = 0; i < kMaxLinkCounters; ++i) {
    const LinkCounters& l = in.links[i];
    wire::LinkCounters& w = out->links()[i];
    w.topic(u8(l.topic));
    w.sender(l.sender);
    w.dropped(l.dropped);
    w.delayed(l.delayed);
    w.duplicated(l.duplicated);
    w.stale(l.stale);
    w.rejected(l.rejected);
  }
  out->forecast_count(in.forecast_count);
  out->forecast_mean(in.forecast_mean);
  out->forecast_rms(in.forecast_rms);
  out->forecast_max(in.forecast_max);
  out->forecast_gap_count(in.forecast_gap_count);
  out->forecast_gap_rms(in.forecast_gap_rms);
}

void to_wire(const Observation& in, wire::Observation* out) {
  out->experiment_id(in.experiment_id);
  out->round(in.round);
  out->cycle(in.cycle);
  out->robot_id(in.robot_id);
  pose_to_wire(in.pose, &out->pose());
  out->speed(in.speed);
  out->percept_count(in.percept_count);
  for (int i = 0; i < kMaxPercepts; ++i) {
    const Percept& p = in.percepts[i];
    wire::Percept& w = out->percepts()[i];
    w.id(p.id);
    w.role(u8(p.role));
    w.fields(p.fields);
    w.distance(p.distance);
    w.angle(p.angle);
  }
  out->wall_distance(in.wall_distance);
  out->wall_angle(in.wall_angle);
  out->wall_ahead(in.wall_ahead);
  out->wall_contact(u8(in.wall_contact));
  out->teammate_contact(u8(in.teammate_contact));
  out->escapee_contact(in.escapee_contact);
  out->round_over(in.round_over);
  out->captured(in.captured);
  out->captor(in.captor);
  out->evaluation(in.evaluation);
  out->escapee_strategy(in.escapee_strategy);
  out->training_round(in.training_round);
  out->eval_index(in.eval_index);
}

void to_wire(const TeamReport& in, wire::TeamReport* out) {
  out->experiment_id(in.experiment_id);
  out->round(in.round);
  out->cycle(in.cycle);
  out->robot_id(in.robot_id);
  pose_to_wire(in.pose, &out->pose());
  out->speed(in.speed);
  out->escapee_seen(in.escapee_seen);
  out->escapee_distance(in.escapee_distance);
  out->escapee_angle(in.escapee_angle);
}

void trace_to_wire(const Trace& in, wire::ActionTrace* out) {
  out->reward(in.reward);
  out->estimate_known(in.estimate_known);
  out->estimate_x(in.estimate_x);
  out->estimate_y(in.estimate_y);
  out->mate(in.mate);
  out->mate_forecast(in.mate_forecast);
  out->mate_x(in.mate_x);
  out->mate_y(in.mate_y);
  out->reports(in.reports);
  out->reports_lost(in.reports_lost);
}

void to_wire(const Action& in, wire::Action* out) {
  out->experiment_id(in.experiment_id);
  out->round(in.round);
  out->cycle(in.cycle);
  out->robot_id(in.robot_id);
  out->move(u8(in.move));
  out->turn(in.turn);
  trace_to_wire(in.trace, &out->trace());
}

void to_wire(const WorldState& in, wire::WorldState* out) {
  out->experiment_id(in.experiment_id);
  out->round(in.round);
  out->cycle(in.cycle);
  out->robot_count(in.robot_count);
  for (int i = 0; i < kMaxRobots; ++i) {
    out->robots()[i].id(in.robots[i].id);
    pose_to_wire(in.robots[i].pose, &out->robots()[i].pose());
  }
  out->rounds_done(in.rounds_done);
  out->captures(in.captures);
  out->last_capture_cycles(in.last_capture_cycles);
  out->sleep_ms(in.sleep_ms);
  out->paused(in.paused);
  out->escapee_strategy(in.escapee_strategy);
  out->state_hash(in.state_hash);
  for (int i = 0; i < kMaxRobots; ++i) {
    out->sees()[i] = in.sees[i];
    trace_to_wire(in.traces[i], &out->traces()[i]);
  }
  out->acted(in.acted);
  out->cycle_latency_us(in.cycle_latency_us);
}

void to_wire(const RoundResult& in, wire::RoundResult* out) {
  out->experiment_id(in.experiment_id);
  out->round(in.round);
  out->captured(in.captured);
  out->cycles(in.cycles);
  out->captor(in.captor);
  out->state_hash(in.state_hash);
  out->evaluation(in.evaluation);
  out->last(in.last);
}

void to_wire(const Control& in, wire::Control* out) {
  out->experiment_id(in.experiment_id);
  out->sender(in.sender);
  out->sequence(in.sequence);
  out->command(u8(in.command));
  out->strategy(u8(in.strategy));
  out->sleep_ms(in.sleep_ms);
  out->robot(in.robot);
  out->keep(in.keep);
}

void to_wire(const HumanInput& in, wire::HumanInput* out) {
  out->experiment_id(in.experiment_id);
  out->sequence(in.sequence);
  out->keys(in.keys);
}

std::optional<Reject> from_wire(const wire::Experiment& in, Experiment* out) {
  // fixed_string truncates at its bound, so this guards a future unbounded IDL change.
  if (in.config_text().size() > kMaxConfigText) return Reject::kOversized;
  out->experiment_id = in.experiment_id();
  out->config_text.assign(in.config_text().c_str(), in.config_text().size());
  return std::nullopt;
}

std::optional<Reject> from_wire(const wire::RobotStatus& in, RobotStatus* out) {
  Checker c;
  out->experiment_id = in.experiment_id();
  out->robot_id = in.robot_id();
  out->kind = static_cast<StatusKind>(in.kind());
  out->rounds_trained = in.rounds_trained();
  out->deadline_expiries = in.deadline_expiries();
  const int n = c.count(in.link_count(), kMaxLinkCounters);
  out->link_count = static_cast<uint8_t>(n);
  out->links = {};
  for (int i = 0; i < n; ++i) {
    const wire::LinkCounters& w = in.links()[i];
    LinkCounters& l = out->links[i];
    l.topic = static_cast<Topic>(w.topic());
    l.sender = w.sender();
    l.dropped = w.dropped();
    l.delayed = w.delayed();
    l.duplicated = w.duplicated();
    l.stale = w.stale();
    l.rejected = w.rejected();
  }
  out->forecast_count = in.forecast_count();
  out->forecast_mean = in.forecast_mean();
  out->forecast_rms = in.forecast_rms();
  out->forecast_max = in.forecast_max();
  out->forecast_gap_count = in.forecast_gap_count();
  out->forecast_gap_rms = in.forecast_gap_rms();
  return c.verdict();
}

std::optional<Reject> from_wire(const wire::Observation& in, Observation* out) {
  Checker c;
  out->experiment_id = in.experiment_id();
  out->round = in.round();
  out->cycle = in.cycle();
  out->robot_id = in.robot_id();
  out->pose = pose_from_wire(in.pose());
  out->speed = in.speed();
  const int n = c.count(in.percept_count(), kMaxPercepts);
  out->percept_count = static_cast<uint8_t>(n);
  out->percepts = {};
  for (int i = 0; i < n; ++i) {
    const wire::Percept& w = in.percepts()[i];
    Percept& p = out->percepts[i];
    p.id = w.id();
    p.role = static_cast<Role>(w.role());
    p.fields = w.fields();
    p.distance = w.distance();
    p.angle = w.angle();
  }
  out->wall_distance = in.wall_distance();
  out->wall_angle = in.wall_angle();
  out->wall_ahead = in.wall_ahead();
  out->wall_contact = static_cast<Contact>(in.wall_contact());
  out->teammate_contact = static_cast<Contact>(in.teammate_contact());
  out->escapee_contact = in.escapee_contact();
  out->round_over = in.round_over();
  out->captured = in.captured();
  out->captor = in.captor();
  out->evaluation = in.evaluation();
  out->escapee_strategy = static_cast<uint8_t>(in.escapee_strategy());
  out->training_round = in.training_round();
  out->eval_index = in.eval_index();
  return c.verdict();
}

std::optional<Reject> from_wire(const wire::TeamReport& in, TeamReport* out) {
  out->experiment_id = in.experiment_id();
  out->round = in.round();
  out->cycle = in.cycle();
  out->robot_id = in.robot_id();
  out->pose = pose_from_wire(in.pose());
  out->speed = in.speed();
  out->escapee_seen = in.escapee_seen();
  out->escapee_distance = in.escapee_distance();
  out->escapee_angle = in.escapee_angle();
  return std::nullopt;
}


Trace trace_from_wire(const wire::ActionTrace& in) {
  Trace t;
  t.reward = in.reward();
  t.estimate_known = in.estimate_known();
  t.estimate_x = in.estimate_x();
  t.estimate_y = in.estimate_y();
  t.mate = in.mate();
  t.mate_forecast = in.mate_forecast();
  t.mate_x = in.mate_x();
  t.mate_y = in.mate_y();
  t.reports = in.reports();
  t.reports_lost = in.reports_lost();
  return t;
}

std::optional<Reject> from_wire(const wire::Action& in, Action* out) {
  out->experiment_id = in.experiment_id();
  out->round = in.round();
  out->cycle = in.cycle();
  out->robot_id = in.robot_id();
  out->move = static_cast<Move>(in.move());
  out->turn = in.turn();
  out->trace = trace_from_wire(in.trace());
  return std::nullopt;
}

std::optional<Reject> from_wire(const wire::WorldState& in, WorldState* out) {
  Checker c;
  out->experiment_id = in.experiment_id();
  out->round = in.round();
  out->cycle = in.cycle();
  const int n = c.count(in.robot_count(), kMaxRobots);
  out->robot_count = static_cast<uint8_t>(n);
  out->robots = {};
  for (int i = 0; i < n; ++i) {
    out->robots[i].id = in.robots()[i].id();
    out->robots[i].pose = pose_from_wire(in.robots()[i].pose());
  }
  out->rounds_done = in.rounds_done();
  out->captures = in.captures();
  out->last_capture_cycles = in.last_capture_cycles();
  out->sleep_ms = in.sleep_ms();
  out->paused = in.paused();
  out->escapee_strategy = static_cast<uint8_t>(in.escapee_strategy());
  out->state_hash = in.state_hash();
  out->sees = {};
  out->traces = {};
  for (int i = 0; i < n; ++i) {
    out->sees[i] = in.sees()[i];
    out->traces[i] = trace_from_wire(in.traces()[i]);
  }
  out->acted = in.acted() & ((n >= 32 ? 0u : (1u << n)) - 1u);  // robots beyond the count acted in no cycle
  out->cycle_latency_us = in.cycle_latency_us();
  return c.verdict();
}

std::optional<Reject> from_wire(const wire::RoundResult& in, RoundResult* out) {
  out->experiment_id = in.experiment_id();
  out->round = in.round();
  out->captured = in.captured();
  out->cycles = in.cycles();
  out->captor = in.captor();
  out->state_hash = in.state_hash();
  out->evaluation = in.evaluation();
  out->last = in.last();
  return std::nullopt;
}

std::optional<Reject> from_wire(const wire::Control& in, Control* out) {
  out->experiment_id = in.experiment_id();
  out->sender = in.sender();
  out->sequence = in.sequence();
  out->command = static_cast<Command>(in.command());
  out->strategy = static_cast<EscapeeStrategy>(in.strategy());
  out->sleep_ms = in.sleep_ms();
  out->robot = in.robot();
  out->keep = in.keep();
  return std::nullopt;
}

std::optional<Reject> from_wire(const wire::HumanInput& in, HumanInput* out) {
  out->experiment_id = in.experiment_id();
  out->sequence = in.sequence();
  out->keys = in.keys();
  return std::nullopt;
}

namespace {
// Per thread: Fast DDS deserializes a taken sample on the thread that takes it.
thread_local uint64_t t_malformed_samples = 0;
}  // namespace

uint64_t malformed_samples() { return t_malformed_samples; }
void detail::count_malformed_sample() { ++t_malformed_samples; }

int32_t claimed_sender(const wire::Experiment&) { return kWorldId; }
int32_t claimed_sender(const wire::RobotStatus& in) { return in.robot_id(); }
int32_t claimed_sender(const wire::Observation&) { return kWorldId; }
int32_t claimed_sender(const wire::TeamReport& in) { return in.robot_id(); }
int32_t claimed_sender(const wire::Action& in) { return in.robot_id(); }
int32_t claimed_sender(const wire::WorldState&) { return kWorldId; }
int32_t claimed_sender(const wire::RoundResult&) { return kWorldId; }
int32_t claimed_sender(const wire::Control& in) { return in.sender(); }
int32_t claimed_sender(const wire::HumanInput&) { return kFirstToolId; }

}  // namespace pursuit::bus
