#include "agents/cooperation_params.hpp"

#include "bus/params.hpp"

namespace pursuit::agents {

std::string CooperationParams::check() const { return bus::check_ranges(*this, "chaser"); }

}  // namespace pursuit::agents
