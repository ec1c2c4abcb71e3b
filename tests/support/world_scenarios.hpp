#pragma once
// Scenario builders for world tests: states with robots at chosen poses, and scripted moves.

#include <initializer_list>

#include "bus/messages.hpp"
#include "world/world_params.hpp"
#include "world/world_state.hpp"

namespace pursuit::world::testing {

/// A round-1, cycle-0 state with the escapee at poses[0] and chaser k at poses[k].
WorldState make_state(std::initializer_list<bus::Pose> poses);

/// Default params with `chasers` chasers.
WorldParams params_with(int chasers);

/// The same move for every slot.
Moves all(bus::Move move);

}  // namespace pursuit::world::testing
