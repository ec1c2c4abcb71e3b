#include "agents/cooperation_params.hpp"

#include <cmath>

namespace pursuit::agents {

namespace {

bool positive(double v) { return std::isfinite(v) && v > 0.0; }

}  // namespace

std::string CooperationParams::check() const {
  if (!(std::isfinite(formation_weight) && formation_weight >= 0.0)) {
    return "chaser.formation_weight must be a finite number >= 0";
  }
  if (peer_deadline_ms == 0) return "chaser.peer_deadline_ms must be >= 1";
  if (!positive(forecast_velocity_noise)) return "chaser.forecast_velocity_noise must be > 0";
  if (!positive(forecast_turn_noise)) return "chaser.forecast_turn_noise must be > 0";
  if (!positive(forecast_position_noise)) return "chaser.forecast_position_noise must be > 0";
  if (!positive(forecast_heading_noise)) return "chaser.forecast_heading_noise must be > 0";
  if (!(forecast_turn_damping >= 0.0 && forecast_turn_damping <= 1.0)) {
    return "chaser.forecast_turn_damping must be in [0, 1]";
  }
  return "";
}

}  // namespace pursuit::agents
