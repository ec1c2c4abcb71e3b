#pragma once
// Scripted stand-ins for the chasers and the escapee, for WorldNode tests over LocalBus: they do
// the hand-shake, answer observations as a script says, and say bye on the last result. Plus
// TapBus, a Bus that forwards to another and lets a test inject samples on any topic.

#include <cstdint>
#include <functional>
#include <map>
#include <vector>

#include "bus/bus.hpp"

namespace pursuit::world::testing {

/// A robot that answers the world by script.
class ScriptedRobot {
 public:
  /// Called for each observation; the default answers with a stop for its (round, cycle).
  using Script = std::function<void(ScriptedRobot&, const bus::Observation&)>;

  /// A robot on `bus` (its self() is the robot id) in experiment `experiment_id`.
  ScriptedRobot(bus::Bus& bus, uint64_t experiment_id);

  /// Subscribes to the experiment, its observations, round results and controls.
  void start();
  /// Publishes an action answering `obs` with `move` (and `turn`).
  void answer(const bus::Observation& obs, bus::Move move = bus::Move::kStop, double turn = 0.0);
  /// Publishes a raw action as this robot.
  void send(const bus::Action& action) { bus_.publish(action); }

  int32_t id() const { return bus_.self(); }
  bus::Bus& bus() { return bus_; }

  Script script;             // how to answer observations
  bool say_ready = true;     // publish kReady on the Experiment
  bool subscribe_observations = true;  // subscribe to pursuit/obs/<id> at start()
  bool say_bye = true;       // publish kBye on the last result
  bool subscribe_controls = true;  // subscribe to pursuit/control at start()
  uint32_t deadline_expiries = 0;  // reported in the bye

  std::vector<bus::Observation> observations;
  std::vector<bus::RoundResult> results;
  std::vector<bus::Control> controls;
  bool got_experiment = false;

 private:
  bus::Bus& bus_;
  uint64_t experiment_id_;
};

/// A Bus that forwards everything to `inner`, but keeps the action handlers so that a test can
/// deliver any Action on any robot's topic (as a rogue DDS participant could).
class TapBus final : public bus::Bus {
 public:
  explicit TapBus(bus::Bus& inner) : inner_(inner) {}

  /// A writer of no endpoint of the network: a rogue participant's.
  static bus::Origin rogue() {
    bus::Origin o;
    o.bytes.fill(0xEE);
    return o;
  }
  /// Delivers `action` to the handler subscribed for pursuit/action/<topic_id>, as written by
  /// `origin` (by default a rogue participant's writer).
  void inject(int32_t topic_id, const bus::Action& action, const bus::Origin& origin = rogue());

  int32_t self() const override { return inner_.self(); }
  void publish(const bus::Experiment& m) override { inner_.publish(m); }
  void publish(const bus::RobotStatus& m) override { inner_.publish(m); }
  void publish(const bus::Observation& m) override { inner_.publish(m); }
  void publish(const bus::TeamReport& m) override { inner_.publish(m); }
  void publish(const bus::Action& m) override { inner_.publish(m); }
  void publish(const bus::WorldState& m) override { inner_.publish(m); }
  void publish(const bus::RoundResult& m) override { inner_.publish(m); }
  void publish(const bus::Control& m) override { inner_.publish(m); }
  void publish(const bus::HumanInput& m) override { inner_.publish(m); }
  void subscribe(bus::Handler<bus::Experiment> h) override { inner_.subscribe(std::move(h)); }
  void subscribe(bus::Handler<bus::RobotStatus> h) override { inner_.subscribe(std::move(h)); }
  void subscribe(int32_t id, bus::Handler<bus::Observation> h) override {
    inner_.subscribe(id, std::move(h));
  }
  void subscribe(int32_t id, bus::Handler<bus::TeamReport> h) override {
    inner_.subscribe(id, std::move(h));
  }
  void subscribe(int32_t id, bus::Handler<bus::Action> h) override;
  void subscribe(bus::Handler<bus::WorldState> h) override { inner_.subscribe(std::move(h)); }
  void subscribe(bus::Handler<bus::RoundResult> h) override { inner_.subscribe(std::move(h)); }
  void subscribe(bus::Handler<bus::Control> h) override { inner_.subscribe(std::move(h)); }
  void subscribe(bus::Handler<bus::HumanInput> h) override { inner_.subscribe(std::move(h)); }
  void on_lost(bus::Handler<bus::Lost> h) override { inner_.on_lost(std::move(h)); }
  void on_liveliness(bus::Handler<bus::Liveliness> h) override { inner_.on_liveliness(std::move(h)); }
  bus::Origin origin() const override { return injecting_ ? injected_ : inner_.origin(); }
  bus::Origin own_origin() const override { return inner_.own_origin(); }
  int matched_readers(bus::Topic topic, int32_t id) const override {
    return inner_.matched_readers(topic, id);
  }
  int matched_writers(bus::Topic topic, int32_t id) const override {
    return inner_.matched_writers(topic, id);
  }
  void set_faults(const bus::FaultParams& f) override { inner_.set_faults(f); }
  bus::Nanos now() const override { return inner_.now(); }
  bus::TimerId set_timer(bus::Nanos after, std::function<void()> fire) override {
    return inner_.set_timer(after, std::move(fire));
  }
  void cancel_timer(bus::TimerId id) override { inner_.cancel_timer(id); }
  bus::Counters& counters() override { return inner_.counters(); }

 private:
  bus::Bus& inner_;
  std::map<int32_t, bus::Handler<bus::Action>> action_handlers_;
  bool injecting_ = false;
  bus::Origin injected_;
};

}  // namespace pursuit::world::testing
