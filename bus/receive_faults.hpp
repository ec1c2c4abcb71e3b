#pragma once
// Receiver-side fault injection, the one implementation both LocalBus and DdsBus use: a
// received observation, report, action or world state first releases the delayed samples now due,
// then is dropped, delayed or duplicated as decide_fault() says for (topic, sender -> self, round,
// cycle). Losses are told to the receiver at once (Bus::on_lost). No DDS here: tests drive it.

#include <memory>

#include "bus/bus.hpp"
#include "bus/delay_line.hpp"

namespace pursuit::bus {

/// Where ReceiveFaults hands on what survives: the bus's handlers.
class FaultSink {
 public:
  virtual ~FaultSink() = default;
  /// Told just before each deliver(): who wrote the sample (a held one keeps its own writer).
  virtual void from(const Origin& /*origin*/) {}
  virtual void deliver(const Observation& msg) = 0;
  virtual void deliver(const TeamReport& msg) = 0;
  virtual void deliver(const Action& msg) = 0;
  virtual void deliver(const WorldState& msg) = 0;
  virtual void lost(const Lost& lost) = 0;
};

/// The faults one receiver applies to its faulted topics (obs, report, action, state).
class ReceiveFaults {
 public:
  /// `self` is the receiver id the fault hash uses.
  explicit ReceiveFaults(int32_t self) : self_(self) {}

  /// Replaces the fault parameters (delayed samples already held stay held).
  void set(const FaultParams& faults);
  /// True if any fault can happen: otherwise receive() is a plain delivery.
  bool active() const { return active_; }

  /// Applies the faults to one received, validated sample written by `origin` and delivers what
  /// survives to `sink`.
  void receive(const Observation& msg, Counters& counters, FaultSink& sink, const Origin& origin = {});
  void receive(const TeamReport& msg, Counters& counters, FaultSink& sink, const Origin& origin = {});
  void receive(const Action& msg, Counters& counters, FaultSink& sink, const Origin& origin = {});
  void receive(const WorldState& msg, Counters& counters, FaultSink& sink, const Origin& origin = {});

  /// Samples held back, all topics.
  int held() const;

 private:
  struct Lines {
    DelayLine<Observation, 16> observation;
    DelayLine<TeamReport> report;
    DelayLine<Action> action;
    DelayLine<WorldState, 16> state;
  };
  template <class T, class Line>
  void apply(Topic topic, int32_t sender, const T& msg, const Origin& origin, Line& line,
             Counters& counters, FaultSink& sink);
  void release_due(uint32_t round, uint32_t cycle, FaultSink& sink);

  int32_t self_;
  FaultParams faults_;
  bool active_ = false;
  std::unique_ptr<Lines> lines_;  // allocated when faults are first set: 60 KB nobody else needs
};

}  // namespace pursuit::bus
