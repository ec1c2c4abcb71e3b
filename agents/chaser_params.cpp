#include "agents/chaser_params.hpp"

#include <sstream>

namespace pursuit::agents {

std::string ChaserParams::check() const {
  std::ostringstream out;
  if (exploration != "softmax" && exploration != "epsilon") {
    out << "chaser.exploration (\"" << exploration << "\") must be \"softmax\" or \"epsilon\"";
  } else if (!(target_near < target_far)) {
    out << "chaser.target_near (" << target_near << ") must be < chaser.target_far (" << target_far
        << ")";
  } else if (temperature_end > temperature_start) {
    out << "chaser.temperature_end (" << temperature_end
        << ") must be <= chaser.temperature_start (" << temperature_start << ")";
  } else if (epsilon_end > epsilon_start) {
    out << "chaser.epsilon_end (" << epsilon_end << ") must be <= chaser.epsilon_start ("
        << epsilon_start << ")";
  }
  if (out.tellp() == 0) return cooperation.check();
  return out.str();
}

}  // namespace pursuit::agents
