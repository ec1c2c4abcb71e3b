#include "agents/chaser_node.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <utility>

#include <spdlog/spdlog.h>

#include "bus/geometry.hpp"
#include "bus/sample_checks.hpp"

namespace pursuit::agents {
namespace {

// Polls for matched readers at start-up this often.
constexpr bus::Nanos kReadyPoll = 10 * bus::kMillis;
// How far past the latest round it knows of an observation may be. The world plays rounds one
// after another, so only a robot that slept through that many rounds could see such a jump; a
// sample beyond it is a lie that, adopted, would make every real observation look stale for good.
constexpr uint64_t kRoundWindow = 1000;
// How many rounds past the latest this chaser knows of (observed, or told by a round result) an
// honest teammate's report can be: one that lost its own observations is behind by cycles, or at
// a round's end by a round; beyond two, a report is no honest teammate's.
constexpr uint64_t kReportRoundWindow = 2;
// How many cycles ahead of its own observation a teammate's report may be held: a fast teammate is
// at most a cycle or two ahead; one further on would push the real reports out as stale.
constexpr uint64_t kAheadCycles = 8;

std::shared_ptr<spdlog::logger> chaser_logger(int32_t id) {
  const std::string name = "chaser." + std::to_string(id);
  if (auto existing = spdlog::get(name)) return existing;
  return spdlog::default_logger()->clone(name);
}

// (round, cycle) as one ordered number.
uint64_t key(uint32_t round, uint32_t cycle) {
  return (static_cast<uint64_t>(round) << 32) | cycle;
}

// This chaser's own sighting of the escapee, if any.
const bus::Percept* own_sighting(const bus::Observation& obs) {
  for (int i = 0; i < obs.percept_count; ++i) {
    const bus::Percept& p = obs.percepts[i];
    if (p.role == bus::Role::kEscapee || p.id == bus::kEscapeeId) return &p;
  }
  return nullptr;
}

}  // namespace

ChaserNode::ChaserNode(bus::Bus& bus, int32_t id, const ChaserParams& params, int chasers,
                       uint64_t experiment_id, uint64_t seed, QTableStore store)
    : bus_(bus),
      id_(id),
      params_(params),
      arena_(params.arena_width, params.arena_height),
      chasers_(chasers),
      experiment_id_(experiment_id),
      seed_(seed),
      store_(std::move(store)),
      log_(chaser_logger(id)),
      log_failure_([log = log_](const std::string& why) { log->error("{}", why); }),
      hunter_(params, id, chasers, seed, &table_),
      signature_(hunter_.discretizer().signature(hunter_.actions().count())) {
  error_ = params_.check();
  if (error_.empty() && (chasers_ < 1 || chasers_ > bus::kMaxChasers)) {
    error_ = "chaser team size " + std::to_string(chasers_) + " is outside 1.." +
             std::to_string(bus::kMaxChasers);
  }
  if (error_.empty() && (id_ < 1 || id_ > chasers_)) {
    error_ = "chaser id " + std::to_string(id_) + " is outside 1.." + std::to_string(chasers_);
  }
  if (error_.empty() && bus_.self() != id_) {
    error_ = "chaser " + std::to_string(id_) + " needs a bus whose self() is its id, got " +
             std::to_string(bus_.self());
  }
  if (!error_.empty()) {
    finished_ = true;
    log_->error("{}", error_);
    return;
  }
  mate_count_ = hunter_.teammate_count();
  for (int i = 0; i < mate_count_; ++i) mates_[i].id = hunter_.teammate_id(i);
}

ChaserNode::~ChaserNode() {
  if (poll_timer_ != 0) bus_.cancel_timer(poll_timer_);
  if (deadline_timer_ != 0) bus_.cancel_timer(deadline_timer_);
  if (!started_) return;
  // Handlers hold `this`: replace them with no-ops (the Bus has no unsubscribe), so a bus that
  // outlives the node (a chaser restarted in one process, in tests) never calls a dead one.
  bus_.subscribe(id_, bus::Handler<bus::Observation>([](const bus::Observation&) {}));
  for (int i = 0; i < mate_count_; ++i) {
    bus_.subscribe(mates_[i].id, bus::Handler<bus::TeamReport>([](const bus::TeamReport&) {}));
  }
  bus_.subscribe(bus::Handler<bus::RoundResult>([](const bus::RoundResult&) {}));
  bus_.subscribe(bus::Handler<bus::Control>([](const bus::Control&) {}));
  bus_.on_lost([](const bus::Lost&) {});
  bus_.on_liveliness([](const bus::Liveliness&) {});
}

ChaserNode::Mate* ChaserNode::mate(int32_t id) {
  for (int i = 0; i < mate_count_; ++i) {
    if (mates_[i].id == id) return &mates_[i];
  }
  return nullptr;
}

ForecastErrorStats ChaserNode::forecast_errors() const {
  ForecastErrorStats all;
  for (int i = 0; i < mate_count_; ++i) all.merge(hunter_.forecast(i).error_stats());
  return all;
}

QTableShape ChaserNode::table_shape(const ChaserParams& params) {
  const Discretizer discretizer(StateLayout::from(params));
  const ActionSet actions(params.advanced);
  return QTableShape{discretizer.signature(actions.count()), actions.count(), discretizer.state_count()};
}

void ChaserNode::start() {
  if (started_ || finished_) return;
  started_ = true;
  const QTableShape shape{signature_, hunter_.actions().count(),
                          hunter_.discretizer().state_count()};
  const std::string err = store_.open(id_, shape, seed_, params_.q_init_scale, &table_);
  if (!err.empty()) {
    error_ = err;
    finished_ = true;
    log_->error("{}", err);
    return;
  }
  saved_rounds_ = table_.rounds_trained();  // as on disk (a new table: as a restart would make it)
  log_->info("Q-table: {} states x {} actions, {} rounds trained{}", table_.states(),
             table_.actions(), table_.rounds_trained(), store_.dir().empty() ? " (in memory)" : "");

  bus_.subscribe(id_, bus::Handler<bus::Observation>([this](const bus::Observation& m) {
                   bus::guarded(log_failure_, "observation", [&] { on_observation(m); });
                 }));
  for (int i = 0; i < mate_count_; ++i) {
    const int32_t topic_id = mates_[i].id;
    bus_.subscribe(topic_id,
                   bus::Handler<bus::TeamReport>([this, topic_id](const bus::TeamReport& m) {
                     bus::guarded(log_failure_, "report", [&] { on_report(topic_id, m); });
                   }));
  }
  bus_.subscribe(bus::Handler<bus::RoundResult>(
      [this](const bus::RoundResult& m) { bus::guarded(log_failure_, "round", [&] { on_round(m); }); }));
  bus_.subscribe(bus::Handler<bus::Control>(
      [this](const bus::Control& m) { bus::guarded(log_failure_, "control", [&] { on_control(m); }); }));
  bus_.on_lost(bus::Handler<bus::Lost>(
      [this](const bus::Lost& m) { bus::guarded(log_failure_, "loss", [&] { on_lost(m); }); }));
  bus_.on_liveliness(bus::Handler<bus::Liveliness>(
      [this](const bus::Liveliness& m) { bus::guarded(log_failure_, "liveliness", [&] { on_liveliness(m); }); }));
  poll_ready();
}

void ChaserNode::poll_ready() {
  poll_timer_ = 0;
  if (ready_ || finished_) return;
  // Announce only once every teammate reads our reports and the world our actions and status, and
  // we know the writers of our observations and of every teammate's reports: a sample published
  // before both ends matched would be lost (over a lossy network discovery stays one-sided for a
  // while), and the barrier would stall. (Our writers are asked first: asking makes them, and the
  // teammates wait to see them.)
  const bool read = bus_.matched_readers(bus::Topic::kReport, id_) >= chasers_ - 1 &&
                    bus_.matched_readers(bus::Topic::kAction, id_) >= 1 &&
                    bus_.matched_readers(bus::Topic::kStatus) >= 1;
  bool heard = bus_.matched_writers(bus::Topic::kObservation, id_) >= 1;
  for (int i = 0; i < mate_count_ && heard; ++i) heard = bus_.matched_writers(bus::Topic::kReport, mates_[i].id) >= 1;
  if (read && heard) {
    publish_status(bus::StatusKind::kReady);
    ready_ = true;
    log_->info("ready");
    return;
  }
  poll_timer_ =
      bus_.set_timer(kReadyPoll, [this] { bus::guarded(log_failure_, "ready poll", [&] { poll_ready(); }); });
}

void ChaserNode::publish_status(bus::StatusKind kind) {
  bus::RobotStatus status;
  status.experiment_id = experiment_id_;
  status.robot_id = id_;
  status.kind = kind;
  status.rounds_trained = table_.rounds_trained();
  if (kind == bus::StatusKind::kBye) {
    bus_.counters().fill(&status);
    ForecastErrorStats gaps;
    for (int i = 0; i < mate_count_; ++i) gaps.merge(hunter_.forecast(i).gap_error_stats());
    const ForecastErrorStats errors = forecast_errors();
    status.forecast_count = errors.count;
    status.forecast_mean = errors.mean();
    status.forecast_rms = errors.rms();
    status.forecast_max = errors.max;
    status.forecast_gap_count = gaps.count;
    status.forecast_gap_rms = gaps.rms();
  }
  bus_.publish(status);
}

bool ChaserNode::accept(const bus::Observation& obs) {
  bus::Reject why = bus::Reject::kOutOfRange;
  bool bad = false;
  if (obs.experiment_id != experiment_id_) {
    why = bus::Reject::kWrongExperiment;
    bad = true;
  } else if (obs.robot_id != id_) {
    why = bus::Reject::kWrongSender;
    bad = true;
  } else if (const auto content = bus::check_content(obs, arena_)) {
    why = *content;
    bad = true;
  } else if (!from_world()) {
    why = bus::Reject::kWrongWriter;  // someone else writing on our observation topic
    bad = true;
  } else if (obs.round > std::max<uint64_t>(have_obs_ ? obs_.round : 0, latest_round_) + kRoundWindow &&
             (have_obs_ || latest_round_ != 0)) {
    why = bus::Reject::kFarFuture;
    bad = true;
  } else if (obs.round < finished_round_ || (obs.round == finished_round_ && !obs.round_over)) {
    why = bus::Reject::kStaleRound;  // that round has ended (possibly told by its RoundResult)
    bad = true;
  } else if (have_obs_) {
    // Only (round, cycle, round_over) after the latest accepted one goes on.
    if (obs.round < obs_.round) {
      why = bus::Reject::kStaleRound;
      bad = true;
    } else if (obs.round == obs_.round) {
      if (obs_.round_over) {
        why = obs.round_over && obs.cycle == obs_.cycle ? bus::Reject::kDuplicate
                                                        : bus::Reject::kStaleRound;
        bad = true;
      } else if (obs.cycle < obs_.cycle) {
        why = bus::Reject::kStaleCycle;
        bad = true;
      } else if (obs.cycle == obs_.cycle && !obs.round_over) {
        why = bus::Reject::kDuplicate;
        bad = true;
      }
    }
  }
  if (bad) {
    bus_.counters().reject(bus::Topic::kObservation, bus::kWorldId, why);
    return false;
  }
  if (!world_.known()) world_ = bus_.origin();  // in one process nobody joined: the first observation's writer is the world
  return true;
}

bool ChaserNode::from_world() const {
  // Until the world is known (a node not started by joining an Experiment sample, in one process),
  // the first writer of a world's sample is taken as the world.
  return !world_.known() || bus_.origin().same_participant(world_);
}

void ChaserNode::on_observation(const bus::Observation& obs) {
  if (finished_ || !accept(obs)) return;
  // The world moved on while we waited (a late report or a slow peer): decide the old cycle now so
  // that learning stays in step, then take the new one.
  if (waiting_) try_pass_barrier(true);
  bus::assign_observation(obs_, obs);
  have_obs_ = true;

  if (obs.round_over) {
    if (round_open_ && obs.round == round_) finish_round(&obs, obs.captured, obs.captor);
    publish_action(obs, ChaserStep{});
    return;
  }
  if (!round_open_ || obs.round != round_) {
    if (round_open_) finish_round(nullptr, false, 0);  // its end never reached us: no bootstrap
    begin_round(obs);
  }
  enter_cycle(obs);
  waiting_ = true;
  try_pass_barrier(false);
  if (waiting_) {
    barrier_waits_++;
    const bus::Nanos deadline =
        static_cast<bus::Nanos>(params_.cooperation.peer_deadline_ms) * bus::kMillis;
    deadline_timer_ =
        bus_.set_timer(deadline, [this] { bus::guarded(log_failure_, "deadline", [&] { on_deadline(); }); });
  }
}

void ChaserNode::enter_cycle(const bus::Observation& obs) {
  const uint64_t now = key(obs.round, obs.cycle);
  for (int i = 0; i < mate_count_; ++i) {
    Mate& m = mates_[i];
    m.current = Held{};
    m.lost = false;
    if (m.ahead.present) {
      const uint64_t k = key(m.ahead.report.round, m.ahead.report.cycle);
      if (k == now) {
        m.current = m.ahead;
        m.ahead = Held{};
      } else if (k < now) {
        // Buffered for a cycle this chaser never observed (its observation was lost).
        bus_.counters().reject(bus::Topic::kReport, m.id, bus::Reject::kStaleCycle);
        m.ahead = Held{};
      }
    }
    if (m.lost_ahead_round != 0) {
      const uint64_t k = key(m.lost_ahead_round, m.lost_ahead_cycle);
      if (k == now) m.lost = true;
      if (k <= now) m.lost_ahead_round = 0;
    }
    if (faulty_ && !m.lost) {
      // A teammate whose observation of this cycle was dropped or delayed cannot report it.
      const bus::FaultDecision d = bus::decide_fault(faults_, bus::Topic::kObservation,
                                                     bus::kWorldId, m.id, obs.round, obs.cycle);
      if (d.drop || d.delay_cycles > 0) m.lost = true;
    }
  }
  bus::TeamReport report;
  report.experiment_id = experiment_id_;
  report.round = obs.round;
  report.cycle = obs.cycle;
  report.robot_id = id_;
  report.pose = obs.pose;
  report.speed = obs.speed;
  if (const bus::Percept* e = own_sighting(obs)) {
    report.escapee_seen = true;
    report.escapee_distance = e->distance;
    report.escapee_angle = e->angle;
  }
  bus_.publish(report);
}

void ChaserNode::on_report(int32_t topic_id, const bus::TeamReport& r) {
  if (finished_) return;
  Mate* m = mate(r.robot_id);
  bus::Reject why = bus::Reject::kOutOfRange;
  bool bad = false;
  if (r.experiment_id != experiment_id_) {
    why = bus::Reject::kWrongExperiment;
    bad = true;
  } else if (m == nullptr || r.robot_id != topic_id) {  // a rogue writer on another's topic
    why = bus::Reject::kWrongSender;
    bad = true;
  } else if (const auto content = bus::check_content(r, arena_)) {
    why = *content;
    bad = true;
  }
  if (bad) {
    bus_.counters().reject(bus::Topic::kReport, topic_id, why);
    return;
  }
  const uint64_t k = key(r.round, r.cycle);
  const uint64_t now = have_obs_ ? key(obs_.round, obs_.cycle) : 0;
  const bool deciding = have_obs_ && !obs_.round_over;
  if (deciding && k == now) {
    if (m->current.present) {
      bus_.counters().reject(bus::Topic::kReport, r.robot_id, bus::Reject::kDuplicate);
      return;
    }
    m->current.present = true;
    m->current.report = r;
    try_pass_barrier(false);
    return;
  }
  if (!have_obs_ || k > now) {
    // Held for a cycle this chaser is about to observe; never for one far on (it would stay).
    const uint64_t base = have_obs_ ? now : key(std::max<uint32_t>(latest_round_, 1), 0);
    const bool near = r.round == (base >> 32) ? r.cycle <= (base & 0xffffffffu) + kAheadCycles
                                              : r.round == (base >> 32) + 1 && r.cycle < kAheadCycles;
    if (!near) {
      // Not held either way. Beyond the rounds the world can be in, it is no honest teammate's; a
      // cycle or two rounds on is what a chaser that lost its own observations (injected loss)
      // sees of honest teammates, timing, not hostility.
      const uint64_t known = std::max<uint64_t>(base >> 32, latest_round_);
      const bool impossible = r.round > known + kReportRoundWindow || r.cycle > params_.max_cycles;
      bus_.counters().reject(bus::Topic::kReport, r.robot_id,
                             impossible ? bus::Reject::kFarFuture : bus::Reject::kFutureCycle);
      return;
    }
    if (m->ahead.present) {
      const uint64_t held = key(m->ahead.report.round, m->ahead.report.cycle);
      if (held == k) {
        bus_.counters().reject(bus::Topic::kReport, r.robot_id, bus::Reject::kDuplicate);
        return;
      }
      if (held > k) {
        bus_.counters().reject(bus::Topic::kReport, r.robot_id, bus::Reject::kStaleCycle);
        return;
      }
    }
    m->ahead.present = true;
    m->ahead.report = r;
    return;
  }
  bus_.counters().reject(
      bus::Topic::kReport, r.robot_id,
      r.round < obs_.round ? bus::Reject::kStaleRound : bus::Reject::kStaleCycle);
}

void ChaserNode::on_lost(const bus::Lost& lost) {
  if (finished_ || lost.topic != bus::Topic::kReport) return;
  Mate* m = mate(lost.sender);
  if (m == nullptr) return;
  const uint64_t k = key(lost.round, lost.cycle);
  const uint64_t now = have_obs_ ? key(obs_.round, obs_.cycle) : 0;
  if (have_obs_ && !obs_.round_over && k == now) {
    m->lost = true;
    try_pass_barrier(false);
  } else if (!have_obs_ || k > now) {
    m->lost_ahead_round = lost.round;
    m->lost_ahead_cycle = lost.cycle;
  }
}

void ChaserNode::on_liveliness(const bus::Liveliness& change) {
  if (finished_) return;
  if (change.topic == bus::Topic::kObservation && change.robot_id == id_) {
    if (change.alive) return;
    // The world crashed or froze: keep what was learned and end, instead of waiting for ever.
    world_lost_ = true;
    const std::string saved = save();
    error_ = "the world was lost (no liveliness on " + bus::topic_name(bus::Topic::kObservation, id_) +
             " within bus.liveliness_ms): " + (saved.empty() ? "Q-table saved" : "and the save failed: " + saved);
    finished_ = true;
    log_->error("{}", error_);
    return;
  }
  if (change.topic != bus::Topic::kReport) return;
  Mate* m = mate(change.robot_id);
  if (m == nullptr || m->gone == !change.alive) return;
  m->gone = !change.alive;
  log_->info("teammate {} {}", change.robot_id, m->gone ? "lost: not waited for" : "is back");
  if (m->gone) try_pass_barrier(false);
}

void ChaserNode::try_pass_barrier(bool force) {
  if (!waiting_) return;
  if (!force) {
    for (int i = 0; i < mate_count_; ++i) {
      if (!mates_[i].current.present && !mates_[i].lost && !mates_[i].gone) return;
    }
  }
  waiting_ = false;
  if (deadline_timer_ != 0) {
    bus_.cancel_timer(deadline_timer_);
    deadline_timer_ = 0;
  }
  decide();
}

void ChaserNode::on_deadline() {
  deadline_timer_ = 0;
  if (!waiting_ || finished_) return;
  deadline_expiries_++;
  bus_.counters().deadline_expired();
  std::string missing;
  for (int i = 0; i < mate_count_; ++i) {
    if (!mates_[i].current.present && !mates_[i].lost) missing += (missing.empty() ? "" : ",") + std::to_string(mates_[i].id);
  }
  log_->debug("round {} cycle {}: peer deadline expired, no report from chaser {}", obs_.round, obs_.cycle, missing);
  try_pass_barrier(true);
}

void ChaserNode::begin_round(const bus::Observation& obs) {
  // A checkpoint's evaluation begins: the table it evaluates goes to disk first, so that a chaser
  // restarted during the evaluation plays it with this table, not with its last periodic save
  // (or none: it played the checkpoint's evaluation rounds untrained).
  if (obs.evaluation && !store_.dir().empty() && table_.rounds_trained() != saved_rounds_) save();
  round_ = obs.round;
  round_open_ = true;
  evaluation_ = obs.evaluation;
  hunter_.begin_round(bus::stream_round(obs), obs.evaluation);
}

void ChaserNode::decide() {
  HeldReports held;
  trace_ = bus::Trace{};
  for (int i = 0; i < mate_count_; ++i) {
    const Mate& m = mates_[i];
    const uint16_t bit = static_cast<uint16_t>(1u << (m.id - 1));
    if (m.current.present) {
      held.by_mate[i] = &m.current.report;
      trace_.reports |= bit;
    }
    if (m.lost) trace_.reports_lost |= bit;
  }
  const HunterStep out = hunter_.step(obs_, held);
  trace_.estimate_known = out.estimate_known;
  if (out.estimate_known) {
    trace_.estimate_x = out.estimate.x;
    trace_.estimate_y = out.estimate.y;
  }
  if (out.nearest >= 0) {
    trace_.mate = mates_[out.nearest].id;
    trace_.mate_forecast = out.nearest_forecast;
    trace_.mate_x = out.nearest_position.x;
    trace_.mate_y = out.nearest_position.y;
  }
  if (out.rewarded) {
    last_reward_ = out.reward;
    last_formation_ = out.formation;
    trace_.reward = out.reward.total() + out.formation;
  }
  if (out.decided) {
    decisions_++;
    last_state_ = out.state;
    last_action_ = out.action;
  }
  publish_action(obs_, out.step);
}

void ChaserNode::finish_round(const bus::Observation* obs, bool captured, int32_t captor) {
  if (!round_open_) return;
  const HunterStep out = hunter_.end_round(obs, captured, captor);
  if (out.rewarded) {
    last_reward_ = out.reward;
    last_formation_ = out.formation;
    trace_ = bus::Trace{};
    trace_.reward = out.reward.total();  // sent with the answer to the round's final observation
  }
  round_open_ = false;
  finished_round_ = round_;
  rounds_done_++;
  if (!evaluation_) {
    // Saturating: a count that wrapped to 0 would restart the exploration schedule.
    if (table_.rounds_trained() < UINT32_MAX) table_.set_rounds_trained(table_.rounds_trained() + 1);
    if (params_.save_every > 0 && table_.rounds_trained() % params_.save_every == 0) save();
  }
}

void ChaserNode::on_round(const bus::RoundResult& result) {
  if (finished_) return;
  if (result.experiment_id != experiment_id_) {
    bus_.counters().reject(bus::Topic::kRound, bus::kWorldId, bus::Reject::kWrongExperiment);
    return;
  }
  if (!from_world()) {
    // Only the world ends rounds: one forged last result would make the whole team say bye.
    bus_.counters().reject(bus::Topic::kRound, bus::kWorldId, bus::Reject::kWrongWriter);
    return;
  }
  if (!world_.known()) world_ = bus_.origin();
  latest_round_ = std::max(latest_round_, result.round);
  // The round's final observation may have been lost: end the round from its result instead.
  if (round_open_ && result.round == round_) {
    if (waiting_) try_pass_barrier(true);
    finish_round(nullptr, result.captured, result.captor);
  }
  if (result.last) {
    save();
    say_bye();
  }
}

void ChaserNode::on_control(const bus::Control& control) {
  if (finished_) return;
  if (control.experiment_id != experiment_id_) {
    bus_.counters().reject(bus::Topic::kControl, control.sender, bus::Reject::kWrongExperiment);
    return;
  }
  // Robots obey the world, which relays what concerns them; ctl and viewers talk to the world.
  if (control.sender != bus::kWorldId) return;
  if (!from_world()) {
    bus_.counters().reject(bus::Topic::kControl, control.sender, bus::Reject::kWrongWriter);
    return;
  }
  if (const auto why = bus::check_content(control)) {
    bus_.counters().reject(bus::Topic::kControl, control.sender, *why);
    return;
  }
  if (!world_.known()) world_ = bus_.origin();
  if (bus::told_to_leave(control, id_, bus_.own_origin())) {
    // Not ours to save: the table learned from a run that went on without this process.
    error_ = "chaser " + std::to_string(id_) + ": the world has another process as chaser " + std::to_string(id_) +
             " (the first to say ready) and told this one to leave: give each robot process its own --id";
    finished_ = true;
    if (poll_timer_ != 0) bus_.cancel_timer(poll_timer_);
    poll_timer_ = 0;
    log_->error("{}", error_);
    return;
  }
  if (control.command == bus::Command::kSave) {
    save();
  } else if (control.command == bus::Command::kStop) {
    save();
    say_bye();
  }
}

std::string ChaserNode::save() {
  if (!started_ || table_.states() == 0) return "";
  publish_status(bus::StatusKind::kSaving);
  const std::string err = store_.save(id_, table_, signature_, seed_);
  if (!err.empty()) {
    error_ = err;
    log_->error("{}", err);
  } else if (!store_.dir().empty()) {
    saved_rounds_ = table_.rounds_trained();
    log_->debug("saved Q-table ({} rounds trained)", table_.rounds_trained());
  }
  // A failed save is said as such: ctl and the page confirmed a save on kSaved whatever happened.
  publish_status(err.empty() ? bus::StatusKind::kSaved : bus::StatusKind::kSaveFailed);
  return err;
}

void ChaserNode::say_bye() {
  if (finished_) return;
  if (waiting_) try_pass_barrier(true);
  publish_status(bus::StatusKind::kBye);
  finished_ = true;
  if (poll_timer_ != 0) {
    bus_.cancel_timer(poll_timer_);
    poll_timer_ = 0;
  }
  if (deadline_timer_ != 0) {
    bus_.cancel_timer(deadline_timer_);
    deadline_timer_ = 0;
  }
  log_->info("bye after {} rounds ({} rounds trained)", rounds_done_, table_.rounds_trained());
}

void ChaserNode::publish_action(const bus::Observation& obs, const ChaserStep& step) {
  bus::Action action;
  action.experiment_id = experiment_id_;
  action.round = obs.round;
  action.cycle = obs.cycle;
  action.robot_id = id_;
  action.move = step.move;
  action.turn = step.turn;
  action.trace = trace_;
  trace_ = bus::Trace{};  // a trace belongs to the decision that made it
  bus_.publish(action);
  actions_sent_++;
}

}  // namespace pursuit::agents
