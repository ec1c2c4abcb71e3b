#pragma once
// DdsBus: the Bus over eProsima Fast DDS, one DomainParticipant per process. Topics, QoS and the
// lockstep protocol follow DESIGN.md; QoS comes from the XML profiles in bus/qos. Fast DDS stays
// behind a pimpl, so nodes and mains that include this header see no DDS and no generated code.
// Threads: Fast DDS's own threads never call node code. Every handler and timer runs on the thread
// that calls spin(), which waits on a WaitSet (or on listener wake-ups, bus.dispatch = listener).

#include <atomic>
#include <functional>
#include <memory>

#include "bus/bus.hpp"
#include "bus/dds/dds_options.hpp"

namespace pursuit::bus {

/// The Bus of one process over Fast DDS.
class DdsBus final : public Bus {
 public:
  /// Creates the participant. Throws std::runtime_error with a one-line message naming the
  /// culprit: bad options, a missing or invalid QoS file, a participant Fast DDS refused.
  explicit DdsBus(const DdsOptions& options);
  /// Deletes every entity and the participant, so no /dev/shm file of this process is left.
  ~DdsBus() override;
  DdsBus(const DdsBus&) = delete;
  DdsBus& operator=(const DdsBus&) = delete;

  int32_t self() const override;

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
  void on_lost(Handler<Lost> handler) override;
  void on_liveliness(Handler<Liveliness> handler) override;

  /// The writer GUID (SampleInfo::publication_handle) of the sample being handled.
  Origin origin() const override;
  Origin own_origin() const override;
  /// Readers of other participants matched to our writer on the topic (creates the writer).
  int matched_readers(Topic topic, int32_t robot_id = 0) const override;
  int matched_writers(Topic topic, int32_t robot_id = 0) const override;
  void set_faults(const FaultParams& faults) override;
  /// Puts every topic but pursuit/experiment into the DDS partition of experiment `experiment_id`,
  /// so that experiments sharing a domain never match each other's endpoints: no sample, heartbeat
  /// or acknowledgement of one reaches the other. Endpoints made before move with it. Throws
  /// std::runtime_error if Fast DDS refuses. Until called: the default partition (tests, tools).
  void set_experiment(uint64_t experiment_id);

  /// Steady clock, ns.
  Nanos now() const override;
  TimerId set_timer(Nanos after, std::function<void()> fire) override;
  void cancel_timer(TimerId id) override;
  Counters& counters() override;

  /// Runs handlers and timers on this thread until `done()` is true or request_stop() was called.
  /// done() is checked after every delivery and timer. Returns true if done() ended it.
  bool spin(const std::function<bool()>& done);
  /// Makes spin() return within a few ms. Async-signal-safe: the mains call it from SIGINT/SIGTERM.
  void request_stop() { stop_.store(true, std::memory_order_relaxed); }
  /// True once request_stop() was called.
  bool stop_requested() const { return stop_.load(std::memory_order_relaxed); }

  /// Samples delivered to handlers so far (benchmarks, tests).
  uint64_t delivered() const;
  /// Times spin() found itself held up for over half the participant lease (the process was
  /// stopped, or a handler took that long) and announced every endpoint again: peers whose lease
  /// of this participant ran out may have dropped what they knew of its readers and writers, and
  /// Fast DDS 2.9.1 does not always learn them again on its own (docs/failures.md).
  uint64_t reannouncements() const;
  /// The first peer reader or writer that was discovered but refused for its QoS (its [bus]
  /// settings differ from ours), as logged; empty if none. Checked with liveliness, every 20 ms.
  const std::string& incompatible_qos() const;
  /// The options in force.
  const DdsOptions& options() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::atomic<bool> stop_{false};
  static_assert(std::atomic<bool>::is_always_lock_free, "request_stop must be signal-safe");
};

}  // namespace pursuit::bus
