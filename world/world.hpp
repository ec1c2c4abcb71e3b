#pragma once
// The pure world core in one include: params, state, arena geometry, physics, sensing, rounds,
// the run schedule.

#include "world/arena.hpp"
#include "world/physics.hpp"
#include "world/rounds.hpp"
#include "world/schedule.hpp"
#include "world/sensing.hpp"
#include "world/world_params.hpp"
#include "world/world_state.hpp"
