#pragma once
// Parameters of the cooperation cores (Section IV): formation reward, teammate forecast (Kalman)
// and escapee fusion. The keys live in the [chaser] section: ChaserParams::visit calls
// CooperationParams::visit, and ChaserParams::check appends CooperationParams::check.

#include <cstdint>
#include <string>

namespace pursuit::agents {

/// Cooperation knobs of a chaser; follows the params convention of bus/params.hpp.
struct CooperationParams {
  bool use_formation = true;         // add the formation reward (Section IV.B) to the learner's reward
  double formation_weight = 1.0;     // its weight (the paper's "rewards and punishment coefficient")
  std::string formation = "team";    // FormationReading: team, own or slot (checked and resolved
                                     // by ChaserParams, which owns the readings)
  uint32_t peer_deadline_ms = 1000;  // how long a chaser waits for its teammates' reports: long enough
                                     // that a loaded machine does not expire it (200 ms did, twice in
                                     // 605k cycles at load 10); only a real loss waits this long
  // Teammate forecast: Kalman filter over a coordinated-turn step, per cycle (teammate_forecast.hpp).
  double forecast_velocity_noise = 1.5;   // process noise: change of a move's displacement per cycle, std per axis (units)
  double forecast_turn_noise = 0.3;       // process noise: turn rate change per cycle, std (rad/cycle)
  double forecast_position_noise = 0.05;  // measurement noise of a reported x, y, std (units)
  double forecast_heading_noise = 0.01;   // measurement noise of a reported heading, std (rad)
  double forecast_turn_damping = 0.8;     // turn rate kept per predicted cycle (1 = constant turn)
  uint32_t escapee_memory_cycles = 10;    // an escapee sighting is kept (stale) this many cycles

  /// Lists every key for the config parser (see bus/params.hpp).
  template <class V>
  void visit(V& v) {
    v("use_formation", use_formation, "add the formation reward of Section IV.B");
    v("formation_weight", formation_weight, "weight of the formation reward", 0.0, 1000.0);
    v("formation", formation,
      "reading of the formation reward: team (change of the team's joint force), own (the change "
      "this chaser's move made), slot (change of its distance to an evenly spread slot)");
    v("peer_deadline_ms", peer_deadline_ms, "wait for teammates' reports at most this long (ms)", 1u, 600000u);
    v("forecast_velocity_noise", forecast_velocity_noise, "teammate forecast: process noise of the displacement per cycle, std per axis", 1e-6, 1e6);
    v("forecast_turn_noise", forecast_turn_noise, "teammate forecast: process noise of turn rate per cycle, std (rad)", 1e-6, 100.0);
    v("forecast_position_noise", forecast_position_noise, "teammate forecast: measurement noise of reported x, y, std", 1e-6, 1e6);
    v("forecast_heading_noise", forecast_heading_noise, "teammate forecast: measurement noise of reported heading, std (rad)", 1e-6, 10.0);
    v("forecast_turn_damping", forecast_turn_damping, "teammate forecast: fraction of the turn rate kept per predicted cycle", 0.0, 1.0);
    v("escapee_memory_cycles", escapee_memory_cycles, "keep the last escapee sighting this many cycles", 0u, 1000000u);
  }
  /// Cross-field checks: "" if fine, else a one-line message naming the key.
  std::string check() const;
};

}  // namespace pursuit::agents
