#pragma once
// The in-process bus: every node of an experiment in one process, one thread, deterministic.
// A LocalNetwork holds one FIFO of published samples and the timers; each node gets its own
// LocalBus endpoint (its identity, subscriptions, counters and receiver-side faults). Samples are
// delivered in publish order, each to its subscribers in the order they subscribed; a timer fires
// only when nothing else can be delivered, on virtual time. This is the fast training mode and the
// oracle the distributed mode is tested against (DESIGN.md, "Determinism").

#include <array>
#include <memory>
#include <vector>

#include "bus/bus.hpp"
#include "bus/receive_faults.hpp"

namespace pursuit::bus {

class LocalBus;

/// The shared medium and scheduler of an in-process experiment.
class LocalNetwork {
 public:
  LocalNetwork();
  ~LocalNetwork();
  LocalNetwork(const LocalNetwork&) = delete;
  LocalNetwork& operator=(const LocalNetwork&) = delete;

  /// A new endpoint for participant `self`; the network owns it and outlives it.
  LocalBus& attach(int32_t self);

  /// Delivers samples and fires timers until `done()` is true (returns true) or nothing is left to
  /// deliver and no timer is pending (returns false: the experiment is stuck or over).
  bool run(const std::function<bool()>& done);
  /// Delivers what is queued and fires due timers up to `until` virtual ns (for tests).
  void run_for(Nanos duration);

  /// Virtual time: advanced only by firing timers.
  Nanos now() const { return now_; }
  /// When true, a timer waits for the real time it is due (so a person can watch); default false.
  void set_real_time(bool on) { real_time_ = on; }

  /// Tells every endpoint reading the per-robot `topic` of `robot_id` that its writer lost (or
  /// regained) liveliness, as DdsBus does when a process dies or freezes. For tests: in one process
  /// nothing dies on its own.
  void set_writer_alive(Topic topic, int32_t robot_id, bool alive);
  /// Samples delivered so far (all endpoints), for benchmarks and tests.
  uint64_t delivered() const { return delivered_; }

  struct Queues;  // per-type sample FIFOs (defined in the .cpp)

 private:
  friend class LocalBus;
  struct Timer {
    Nanos due = 0;
    uint64_t seq = 0;
    TimerId id = 0;
    std::function<void()> fire;
  };

  template <class T>
  void enqueue(Topic topic, int32_t key, const T& msg, const Origin& origin);
  bool deliver_one();
  bool fire_next_timer(Nanos limit);
  TimerId add_timer(Nanos after, std::function<void()> fire);
  void cancel_timer(TimerId id);
  int subscribers(Topic topic, int32_t key, const LocalBus* except) const;
  /// Recounts readers_ after a subscription changed (subscribers() asks for it).
  void recount_readers() const;

  std::unique_ptr<Queues> queues_;
  std::vector<std::unique_ptr<LocalBus>> endpoints_;
  std::vector<Timer> timers_;
  TimerId next_timer_id_ = 1;
  uint64_t timer_seq_ = 0;
  Nanos now_ = 0;
  bool real_time_ = false;
  int64_t real_start_ns_ = -1;
  uint64_t delivered_ = 0;
  // How many endpoints read each (topic, robot slot) (slot 0 for the shared topics): every
  // publish asks, subscriptions change rarely.
  mutable std::array<std::array<uint8_t, kMaxRobots + 1>, kTopicCount> readers_{};
  mutable bool readers_stale_ = true;
};

/// One node's endpoint on a LocalNetwork.
class LocalBus final : public Bus, private FaultSink {
 public:
  LocalBus(LocalNetwork& network, int32_t self);

  int32_t self() const override { return self_; }

  void publish(const Experiment& msg) override;
  void publish(const RobotStatus& msg) override;
  void publish(const Observation& msg) override;
  void publish(const TeamReport& msg) override;
  void publish(const Action& msg) override;
  void publish(const WorldState& msg) override;
  void publish(const RoundResult& msg) override;
  void publish(const Control& msg) override;
  void publish(const HumanInput& msg) override;

  void subscribe(Handler<Experiment> handler) override;
  void subscribe(Handler<RobotStatus> handler) override;
  void subscribe(int32_t robot_id, Handler<Observation> handler) override;
  void subscribe(int32_t robot_id, Handler<TeamReport> handler) override;
  void subscribe(int32_t robot_id, Handler<Action> handler) override;
  void subscribe(Handler<WorldState> handler) override;
  void subscribe(Handler<RoundResult> handler) override;
  void subscribe(Handler<Control> handler) override;
  void subscribe(Handler<HumanInput> handler) override;
  void on_lost(Handler<Lost> handler) override { lost_ = std::move(handler); }
  void on_liveliness(Handler<Liveliness> handler) override { liveliness_ = std::move(handler); }

  Origin origin() const override { return current_; }
  Origin own_origin() const override { return writer(Topic::kStatus, 0); }
  /// The origin receivers see for this endpoint's samples on (topic, key) (for tests that tell a
  /// node who its world is).
  Origin writer(Topic topic, int32_t key = 0) const;
  int matched_readers(Topic topic, int32_t robot_id = 0) const override;
  /// No discovery in one process: every other endpoint on the network counts as a writer.
  int matched_writers(Topic topic, int32_t robot_id = 0) const override;
  void set_faults(const FaultParams& faults) override;

  Nanos now() const override { return network_.now(); }
  TimerId set_timer(Nanos after, std::function<void()> fire) override;
  void cancel_timer(TimerId id) override;
  Counters& counters() override { return counters_; }

 private:
  friend class LocalNetwork;
  /// Handlers of one per-robot topic, by robot slot (escapee, world, chasers 1..15).
  template <class T>
  using PerRobot = std::array<Handler<T>, kMaxRobots + 1>;

  template <class T>
  void receive(const T& msg, const Handler<T>& handler, const Origin& origin);
  /// Calls `handler` with origin() telling `origin`.
  template <class T>
  void call(const Handler<T>& handler, const T& msg, const Origin& origin);
  void from(const Origin& origin) override { from_ = origin; }
  // FaultSink: what survives fault injection goes to this endpoint's handlers.
  void deliver(const Observation& msg) override;
  void deliver(const TeamReport& msg) override;
  void deliver(const Action& msg) override;
  void deliver(const WorldState& msg) override;
  void lost(const Lost& lost) override;
  /// True if this endpoint has a handler for (topic, slot) (slot ignored for shared topics).
  bool reads(Topic topic, int slot) const;
  /// Fills writers_ once the attach order is known.
  void set_index(uint32_t index);
  /// writer(topic, key) from the table (a bad robot id, which has no slot, is worked out).
  Origin writer_of(Topic topic, int32_t key) const;

  LocalNetwork& network_;
  int32_t self_;
  uint32_t index_ = 0;  // 1-based attach order: the participant part of its origins
  // writer(topic, key) of every (topic, robot slot), made once: building the 16 bytes on each
  // publish cost a store-forwarding stall per sample.
  std::array<std::array<Origin, kMaxRobots + 1>, kTopicCount> writers_{};
  Origin current_;      // of the sample being delivered
  Origin from_;         // of the sample fault injection delivers next
  Counters counters_;
  ReceiveFaults faults_;
  Handler<Lost> lost_;
  Handler<Liveliness> liveliness_;

  Handler<Experiment> experiment_;
  Handler<RobotStatus> status_;
  PerRobot<Observation> observation_;
  PerRobot<TeamReport> report_;
  PerRobot<Action> action_;
  Handler<WorldState> state_;
  Handler<RoundResult> round_;
  Handler<Control> control_;
  Handler<HumanInput> human_;

};

/// Slot of a robot id in per-robot tables: escapee 0, world 1, chasers 2..; -1 if out of range.
int robot_slot(int32_t robot_id);

}  // namespace pursuit::bus
