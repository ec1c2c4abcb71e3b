#include "bus/local_bus.hpp"

#include <chrono>
#include <thread>
#include <tuple>
#include <utility>

namespace pursuit::bus {
namespace {

// A FIFO that reallocates only when it grows, and keeps a retired buffer alive until the sample
// being delivered is done with (handlers publish while a reference to the front is held).
// A sample's copy into the queue: whole, except an observation's unused percepts.
template <class T>
void copy_sample(T& to, const T& from) {
  to = from;
}
void copy_sample(Observation& to, const Observation& from) { assign_observation(to, from); }

template <class T>
class Ring {
 public:
  Ring() : buf_(new T[kInitial]), cap_(kInitial) {}
  void push(const T& msg) {
    if (count_ == cap_) grow();
    copy_sample(buf_[(head_ + count_) & (cap_ - 1)], msg);
    count_++;
  }
  const T& front() const { return buf_[head_]; }
  void pop() {
    head_ = (head_ + 1) & (cap_ - 1);
    count_--;
  }
  bool empty() const { return count_ == 0; }
  void release_retired() {
    if (!retired_.empty()) retired_.clear();
  }

 private:
  static constexpr std::size_t kInitial = 16;
  void grow() {
    std::unique_ptr<T[]> bigger(new T[cap_ * 2]);
    for (std::size_t i = 0; i < count_; ++i) bigger[i] = buf_[(head_ + i) & (cap_ - 1)];
    retired_.push_back(std::move(buf_));
    buf_ = std::move(bigger);
    cap_ *= 2;
    head_ = 0;
  }
  std::unique_ptr<T[]> buf_;
  std::size_t cap_;
  std::size_t head_ = 0;
  std::size_t count_ = 0;
  std::vector<std::unique_ptr<T[]>> retired_;
};

struct Tag {
  Topic topic = Topic::kExperiment;
  int32_t key = 0;  // robot id of per-robot topics
  Origin origin;    // the publishing endpoint and topic
};

int64_t wall_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

}  // namespace

int robot_slot(int32_t robot_id) {
  if (robot_id < kEscapeeId || robot_id > kMaxChasers) return -1;
  return robot_id + 1;
}

struct LocalNetwork::Queues {
  Ring<Tag> order;
  Ring<Experiment> experiment;
  Ring<RobotStatus> status;
  Ring<Observation> observation;
  Ring<TeamReport> report;
  Ring<Action> action;
  Ring<WorldState> state;
  Ring<RoundResult> round;
  Ring<Control> control;
  Ring<HumanInput> human;

  void release_retired() {
    order.release_retired();
    experiment.release_retired();
    status.release_retired();
    observation.release_retired();
    report.release_retired();
    action.release_retired();
    state.release_retired();
    round.release_retired();
    control.release_retired();
    human.release_retired();
  }
};

namespace {
template <class T>
Ring<T>& ring(LocalNetwork::Queues& q);
}  // namespace

LocalNetwork::LocalNetwork() : queues_(std::make_unique<Queues>()) {}
LocalNetwork::~LocalNetwork() = default;

LocalBus& LocalNetwork::attach(int32_t self) {
  endpoints_.push_back(std::make_unique<LocalBus>(*this, self));
  readers_stale_ = true;
  endpoints_.back()->set_index(static_cast<uint32_t>(endpoints_.size()));
  return *endpoints_.back();
}

bool LocalBus::reads(Topic topic, int slot) const {
  switch (topic) {
    case Topic::kExperiment: return static_cast<bool>(experiment_);
    case Topic::kStatus: return static_cast<bool>(status_);
    case Topic::kObservation: return slot >= 0 && observation_[slot];
    case Topic::kReport: return slot >= 0 && report_[slot];
    case Topic::kAction: return slot >= 0 && action_[slot];
    case Topic::kState: return static_cast<bool>(state_);
    case Topic::kRound: return static_cast<bool>(round_);
    case Topic::kControl: return static_cast<bool>(control_);
    case Topic::kHuman: return static_cast<bool>(human_);
  }
  return false;
}

void LocalNetwork::recount_readers() const {
  for (auto& row : readers_) row.fill(0);
  for (int t = 0; t < kTopicCount; ++t) {
    const Topic topic = static_cast<Topic>(t);
    for (int slot = 0; slot < (per_robot(topic) ? kMaxRobots + 1 : 1); ++slot) {
      for (const auto& e : endpoints_) readers_[t][slot] += e->reads(topic, slot) ? 1 : 0;
    }
  }
  readers_stale_ = false;
}

int LocalNetwork::subscribers(Topic topic, int32_t key, const LocalBus* except) const {
  const int slot = per_robot(topic) ? robot_slot(key) : 0;
  if (slot < 0) return 0;
  if (readers_stale_) recount_readers();
  const int n = readers_[static_cast<int>(topic)][slot];
  return except != nullptr && except->reads(topic, slot) ? n - 1 : n;
}

void LocalNetwork::set_writer_alive(Topic topic, int32_t robot_id, bool alive) {
  const int slot = robot_slot(robot_id);
  if (slot < 0) return;
  for (const auto& e : endpoints_) {
    const bool reads = (topic == Topic::kObservation && e->observation_[slot]) ||
                       (topic == Topic::kReport && e->report_[slot]) ||
                       (topic == Topic::kAction && e->action_[slot]);
    if (!reads || !e->liveliness_) continue;
    const Handler<Liveliness> handler = e->liveliness_;  // a copy: the handler may replace itself
    handler(Liveliness{topic, robot_id, alive});
  }
}

#define PURSUIT_RING(Type, member) \
  template <>                      \
  Ring<Type>& ring<Type>(LocalNetwork::Queues & q) { return q.member; }
namespace {
PURSUIT_RING(Experiment, experiment)
PURSUIT_RING(RobotStatus, status)
PURSUIT_RING(Observation, observation)
PURSUIT_RING(TeamReport, report)
PURSUIT_RING(Action, action)
PURSUIT_RING(WorldState, state)
PURSUIT_RING(RoundResult, round)
PURSUIT_RING(Control, control)
PURSUIT_RING(HumanInput, human)
}  // namespace
#undef PURSUIT_RING

template <class T>
void LocalNetwork::enqueue(Topic topic, int32_t key, const T& msg, const Origin& origin) {
  // A sample nobody reads costs nothing (WorldState without a viewer, for instance).
  if (subscribers(topic, key, nullptr) == 0) return;
  ring<T>(*queues_).push(msg);
  queues_->order.push(Tag{topic, key, origin});
}

bool LocalNetwork::deliver_one() {
  Queues& q = *queues_;
  if (q.order.empty()) return false;
  const Tag tag = q.order.front();
  q.order.pop();
  const int slot = robot_slot(tag.key);
  // Endpoints attached during delivery are not served this sample: iterate over a fixed count.
  const std::size_t n = endpoints_.size();
  switch (tag.topic) {
    case Topic::kExperiment: {
      const Experiment& m = q.experiment.front();
      for (std::size_t i = 0; i < n; ++i) {
        if (endpoints_[i]->experiment_) endpoints_[i]->call(endpoints_[i]->experiment_, m, tag.origin);
      }
      q.experiment.pop();
      break;
    }
    case Topic::kStatus: {
      const RobotStatus& m = q.status.front();
      for (std::size_t i = 0; i < n; ++i) {
        if (endpoints_[i]->status_) endpoints_[i]->call(endpoints_[i]->status_, m, tag.origin);
      }
      q.status.pop();
      break;
    }
    case Topic::kObservation: {
      const Observation& m = q.observation.front();
      for (std::size_t i = 0; i < n; ++i) {
        LocalBus& e = *endpoints_[i];
        if (e.observation_[slot]) {
          e.receive(m, e.observation_[slot], tag.origin);
        }
      }
      q.observation.pop();
      break;
    }
    case Topic::kReport: {
      const TeamReport& m = q.report.front();
      for (std::size_t i = 0; i < n; ++i) {
        LocalBus& e = *endpoints_[i];
        if (e.report_[slot]) {
          e.receive(m, e.report_[slot], tag.origin);
        }
      }
      q.report.pop();
      break;
    }
    case Topic::kAction: {
      const Action& m = q.action.front();
      for (std::size_t i = 0; i < n; ++i) {
        LocalBus& e = *endpoints_[i];
        if (e.action_[slot]) {
          e.receive(m, e.action_[slot], tag.origin);
        }
      }
      q.action.pop();
      break;
    }
    case Topic::kState: {
      const WorldState& m = q.state.front();
      for (std::size_t i = 0; i < n; ++i) {
        LocalBus& e = *endpoints_[i];
        if (e.state_) {
          e.receive(m, e.state_, tag.origin);
        }
      }
      q.state.pop();
      break;
    }
    case Topic::kRound: {
      const RoundResult& m = q.round.front();
      for (std::size_t i = 0; i < n; ++i) {
        if (endpoints_[i]->round_) endpoints_[i]->call(endpoints_[i]->round_, m, tag.origin);
      }
      q.round.pop();
      break;
    }
    case Topic::kControl: {
      const Control& m = q.control.front();
      for (std::size_t i = 0; i < n; ++i) {
        if (endpoints_[i]->control_) endpoints_[i]->call(endpoints_[i]->control_, m, tag.origin);
      }
      q.control.pop();
      break;
    }
    case Topic::kHuman: {
      const HumanInput& m = q.human.front();
      for (std::size_t i = 0; i < n; ++i) {
        if (endpoints_[i]->human_) endpoints_[i]->call(endpoints_[i]->human_, m, tag.origin);
      }
      q.human.pop();
      break;
    }
  }
  q.release_retired();
  delivered_++;
  return true;
}

TimerId LocalNetwork::add_timer(Nanos after, std::function<void()> fire) {
  const TimerId id = next_timer_id_++;
  timers_.push_back(Timer{now_ + (after < 0 ? 0 : after), timer_seq_++, id, std::move(fire)});
  return id;
}

void LocalNetwork::cancel_timer(TimerId id) {
  for (std::size_t i = 0; i < timers_.size(); ++i) {
    if (timers_[i].id == id) {
      timers_.erase(timers_.begin() + static_cast<std::ptrdiff_t>(i));
      return;
    }
  }
}

bool LocalNetwork::fire_next_timer(Nanos limit) {
  if (timers_.empty()) return false;
  std::size_t best = 0;
  for (std::size_t i = 1; i < timers_.size(); ++i) {
    if (std::tie(timers_[i].due, timers_[i].seq) < std::tie(timers_[best].due, timers_[best].seq)) best = i;
  }
  if (timers_[best].due > limit) return false;
  Timer timer = std::move(timers_[best]);
  timers_.erase(timers_.begin() + static_cast<std::ptrdiff_t>(best));
  if (timer.due > now_) {
    if (real_time_) {
      if (real_start_ns_ < 0) real_start_ns_ = wall_ns() - now_;
      const int64_t wait = real_start_ns_ + timer.due - wall_ns();
      if (wait > 0) std::this_thread::sleep_for(std::chrono::nanoseconds(wait));
    }
    now_ = timer.due;
  }
  timer.fire();
  return true;
}

bool LocalNetwork::run(const std::function<bool()>& done) {
  constexpr Nanos kForever = INT64_MAX;
  while (!done()) {
    if (deliver_one()) continue;
    if (!fire_next_timer(kForever)) return false;
  }
  return true;
}

void LocalNetwork::run_for(Nanos duration) {
  const Nanos limit = now_ + duration;
  for (;;) {
    if (deliver_one()) continue;
    if (!fire_next_timer(limit)) break;
  }
  if (now_ < limit) now_ = limit;
}

// ---- LocalBus ----

LocalBus::LocalBus(LocalNetwork& network, int32_t self) : network_(network), self_(self), faults_(self) {}

Origin LocalBus::writer(Topic topic, int32_t key) const {
  // The endpoint stands for a participant, (topic, key) for its writer.
  Origin o;
  for (int i = 0; i < 4; ++i) o.bytes[i] = static_cast<uint8_t>(index_ >> (8 * i));
  o.bytes[12] = static_cast<uint8_t>(topic);
  o.bytes[13] = static_cast<uint8_t>(key);
  o.bytes[15] = 1;  // never all zero
  return o;
}

void LocalBus::set_index(uint32_t index) {
  index_ = index;
  for (int t = 0; t < kTopicCount; ++t) {
    const Topic topic = static_cast<Topic>(t);
    for (int slot = 0; slot < kMaxRobots + 1; ++slot) {
      writers_[t][slot] = writer(topic, per_robot(topic) ? slot - 1 : 0);  // slot s is robot s - 1
    }
  }
}

Origin LocalBus::writer_of(Topic topic, int32_t key) const {
  const int slot = per_robot(topic) ? robot_slot(key) : 0;
  return slot >= 0 ? writers_[static_cast<int>(topic)][slot] : writer(topic, key);
}

template <class T>
void LocalBus::call(const Handler<T>& handler, const T& msg, const Origin& origin) {
  const Origin before = current_;
  current_ = origin;
  handler(msg);
  current_ = before;
}

void LocalBus::publish(const Experiment& msg) { network_.enqueue(Topic::kExperiment, 0, msg, writer_of(Topic::kExperiment, 0)); }
void LocalBus::publish(const RobotStatus& msg) { network_.enqueue(Topic::kStatus, 0, msg, writer_of(Topic::kStatus, 0)); }
void LocalBus::publish(const Observation& msg) {
  network_.enqueue(Topic::kObservation, msg.robot_id, msg, writer_of(Topic::kObservation, msg.robot_id));
}
void LocalBus::publish(const TeamReport& msg) { network_.enqueue(Topic::kReport, msg.robot_id, msg, writer_of(Topic::kReport, msg.robot_id)); }
void LocalBus::publish(const Action& msg) { network_.enqueue(Topic::kAction, msg.robot_id, msg, writer_of(Topic::kAction, msg.robot_id)); }
void LocalBus::publish(const WorldState& msg) { network_.enqueue(Topic::kState, 0, msg, writer_of(Topic::kState, 0)); }
void LocalBus::publish(const RoundResult& msg) { network_.enqueue(Topic::kRound, 0, msg, writer_of(Topic::kRound, 0)); }
void LocalBus::publish(const Control& msg) { network_.enqueue(Topic::kControl, 0, msg, writer_of(Topic::kControl, 0)); }
void LocalBus::publish(const HumanInput& msg) { network_.enqueue(Topic::kHuman, 0, msg, writer_of(Topic::kHuman, 0)); }

void LocalBus::subscribe(Handler<Experiment> h) { network_.readers_stale_ = true; experiment_ = std::move(h); }
void LocalBus::subscribe(Handler<RobotStatus> h) { network_.readers_stale_ = true; status_ = std::move(h); }
void LocalBus::subscribe(Handler<WorldState> h) { network_.readers_stale_ = true; state_ = std::move(h); }
void LocalBus::subscribe(Handler<RoundResult> h) { network_.readers_stale_ = true; round_ = std::move(h); }
void LocalBus::subscribe(Handler<Control> h) { network_.readers_stale_ = true; control_ = std::move(h); }
void LocalBus::subscribe(Handler<HumanInput> h) { network_.readers_stale_ = true; human_ = std::move(h); }
void LocalBus::subscribe(int32_t robot_id, Handler<Observation> h) {
  network_.readers_stale_ = true;
  const int slot = robot_slot(robot_id);
  if (slot >= 0) observation_[slot] = std::move(h);
}
void LocalBus::subscribe(int32_t robot_id, Handler<TeamReport> h) {
  network_.readers_stale_ = true;
  const int slot = robot_slot(robot_id);
  if (slot >= 0) report_[slot] = std::move(h);
}
void LocalBus::subscribe(int32_t robot_id, Handler<Action> h) {
  network_.readers_stale_ = true;
  const int slot = robot_slot(robot_id);
  if (slot >= 0) action_[slot] = std::move(h);
}

int LocalBus::matched_readers(Topic topic, int32_t robot_id) const {
  return network_.subscribers(topic, robot_id, this);
}

int LocalBus::matched_writers(Topic, int32_t) const {
  return static_cast<int>(network_.endpoints_.size()) - 1;
}

void LocalBus::set_faults(const FaultParams& faults) { faults_.set(faults); }

TimerId LocalBus::set_timer(Nanos after, std::function<void()> fire) {
  return network_.add_timer(after, std::move(fire));
}
void LocalBus::cancel_timer(TimerId id) { network_.cancel_timer(id); }

template <class T>
void LocalBus::receive(const T& msg, const Handler<T>& handler, const Origin& origin) {
  if (faults_.active()) {
    faults_.receive(msg, counters_, *this, origin);
  } else {
    call(handler, msg, origin);
  }
}

void LocalBus::deliver(const Observation& m) {
  if (const int slot = robot_slot(m.robot_id); slot >= 0 && observation_[slot]) call(observation_[slot], m, from_);
}
void LocalBus::deliver(const TeamReport& m) {
  if (const int slot = robot_slot(m.robot_id); slot >= 0 && report_[slot]) call(report_[slot], m, from_);
}
void LocalBus::deliver(const Action& m) {
  if (const int slot = robot_slot(m.robot_id); slot >= 0 && action_[slot]) call(action_[slot], m, from_);
}
void LocalBus::deliver(const WorldState& m) {
  if (state_) call(state_, m, from_);
}
void LocalBus::lost(const Lost& l) {
  if (lost_) lost_(l);
}

}  // namespace pursuit::bus
