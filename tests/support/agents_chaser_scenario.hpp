#pragma once
// A scripted world and scripted teammates around one ChaserNode on a LocalNetwork: the tests
// publish exactly the observations and reports a scenario needs and read back what the chaser sent.

#include <cstdint>
#include <vector>

#include "bus/local_bus.hpp"
#include "bus/messages.hpp"

namespace pursuit::agents::testing {

constexpr uint64_t kExperiment = 0xfeedbeefULL;

/// One chaser's surroundings: the world (id 0) and teammates 2..n as bare endpoints.
class ChaserScenario {
 public:
  /// A team of `chasers`; the chaser under test is id 1 on `chaser_bus()`.
  explicit ChaserScenario(int chasers = 3) : chasers_(chasers) {
    chaser_ = &network_.attach(1);
    world_ = &network_.attach(bus::kWorldId);
    world_->subscribe(
        1, bus::Handler<bus::Action>([this](const bus::Action& a) { actions.push_back(a); }));
    world_->subscribe(bus::Handler<bus::RobotStatus>(
        [this](const bus::RobotStatus& s) { statuses.push_back(s); }));
    for (int32_t id = 2; id <= chasers_; ++id) {
      bus::LocalBus& mate = network_.attach(id);
      mate.subscribe(1, bus::Handler<bus::TeamReport>(
                            [this](const bus::TeamReport& r) { reports.push_back(r); }));
      mates_.push_back(&mate);
    }
  }

  bus::LocalNetwork& network() { return network_; }
  bus::LocalBus& chaser_bus() { return *chaser_; }
  bus::LocalBus& world() { return *world_; }
  /// Teammate `id` (2..n).
  bus::LocalBus& mate(int32_t id) { return *mates_[static_cast<std::size_t>(id - 2)]; }

  /// An observation for chaser 1 at (round, cycle), at (x, y) heading +x, seeing the escapee
  /// `escapee_distance` straight ahead (none when <= 0), walls far away.
  static bus::Observation observation(uint32_t round, uint32_t cycle,
                                      double escapee_distance = 100.0, double x = 300.0,
                                      double y = 300.0) {
    bus::Observation o;
    o.experiment_id = kExperiment;
    o.round = round;
    o.cycle = cycle;
    o.robot_id = 1;
    o.pose = {x, y, 0.0};
    o.speed = 0.0;
    o.wall_distance = 250.0;
    o.wall_angle = 0.0;
    o.wall_ahead = 250.0;
    if (escapee_distance > 0.0) {
      o.percept_count = 1;
      o.percepts[0].id = bus::kEscapeeId;
      o.percepts[0].role = bus::Role::kEscapee;
      o.percepts[0].fields = bus::kFarField;
      o.percepts[0].distance = escapee_distance;
      o.percepts[0].angle = 0.0;
    }
    return o;
  }
  /// Teammate `id`'s report of (round, cycle) from (x, y), not seeing the escapee.
  static bus::TeamReport report(int32_t id, uint32_t round, uint32_t cycle, double x = 200.0,
                                double y = 200.0) {
    bus::TeamReport r;
    r.experiment_id = kExperiment;
    r.round = round;
    r.cycle = cycle;
    r.robot_id = id;
    r.pose = {x, y, 0.0};
    r.speed = 2.5;
    return r;
  }

  /// The world publishes `obs`.
  void send(const bus::Observation& obs) { world_->publish(obs); }
  /// Teammate `r.robot_id` publishes `r`.
  void send(const bus::TeamReport& r) { mate(r.robot_id).publish(r); }
  /// Every teammate reports (round, cycle).
  void send_reports(uint32_t round, uint32_t cycle) {
    for (int32_t id = 2; id <= chasers_; ++id) send(report(id, round, cycle));
  }
  /// Delivers until `actions` holds `n` actions or nothing is left; true when reached.
  bool run_until_actions(std::size_t n) {
    return network_.run([&] { return actions.size() >= n; });
  }
  /// Delivers everything queued and fires timers due within `ns` of virtual time.
  void settle(bus::Nanos ns = 0) { network_.run_for(ns); }

  std::vector<bus::Action> actions;
  std::vector<bus::RobotStatus> statuses;
  std::vector<bus::TeamReport> reports;

 private:
  int chasers_;
  bus::LocalNetwork network_;
  bus::LocalBus* chaser_ = nullptr;
  bus::LocalBus* world_ = nullptr;
  std::vector<bus::LocalBus*> mates_;
};

}  // namespace pursuit::agents::testing
