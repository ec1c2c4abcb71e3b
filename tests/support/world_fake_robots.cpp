#include "tests/support/world_fake_robots.hpp"

namespace pursuit::world::testing {

ScriptedRobot::ScriptedRobot(bus::Bus& bus, uint64_t experiment_id)
    : bus_(bus), experiment_id_(experiment_id) {}

void ScriptedRobot::start() {
  bus_.subscribe(bus::Handler<bus::Experiment>([this](const bus::Experiment& e) {
    if (e.experiment_id != experiment_id_) return;
    got_experiment = true;
    if (!say_ready) return;
    bus::RobotStatus status;
    status.experiment_id = experiment_id_;
    status.robot_id = id();
    status.kind = bus::StatusKind::kReady;
    bus_.publish(status);
  }));
  if (subscribe_observations) {
    bus_.subscribe(id(), bus::Handler<bus::Observation>([this](const bus::Observation& o) {
      observations.push_back(o);
      if (script) {
        script(*this, o);
      } else {
        answer(o);
      }
    }));
  }
  bus_.subscribe(bus::Handler<bus::RoundResult>([this](const bus::RoundResult& r) {
    results.push_back(r);
    if (!r.last || !say_bye) return;
    bus::RobotStatus status;
    status.experiment_id = experiment_id_;
    status.robot_id = id();
    status.kind = bus::StatusKind::kBye;
    status.deadline_expiries = deadline_expiries;
    bus_.counters().fill(&status);
    bus_.publish(status);
  }));
  if (subscribe_controls) {
    bus_.subscribe(bus::Handler<bus::Control>([this](const bus::Control& c) { controls.push_back(c); }));
  }
}

void ScriptedRobot::answer(const bus::Observation& obs, bus::Move move, double turn) {
  bus::Action a;
  a.experiment_id = experiment_id_;
  a.round = obs.round;
  a.cycle = obs.cycle;
  a.robot_id = id();
  a.move = move;
  a.turn = turn;
  bus_.publish(a);
}

void TapBus::subscribe(int32_t id, bus::Handler<bus::Action> h) {
  action_handlers_[id] = h;
  inner_.subscribe(id, std::move(h));
}

void TapBus::inject(int32_t topic_id, const bus::Action& action, const bus::Origin& origin) {
  auto it = action_handlers_.find(topic_id);
  if (it == action_handlers_.end() || !it->second) return;
  injecting_ = true;
  injected_ = origin;
  it->second(action);
  injecting_ = false;
}

}  // namespace pursuit::world::testing
