#pragma once
// What each robot perceives, in its own polar frame (the paper's Section II): the far field (a fan
// of +-far_half_angle out to far_range) and the near field (a circle of near_range), walls, and
// the observation the world sends it each cycle.

#include <cstdint>

#include "bus/messages.hpp"
#include "world/world_params.hpp"
#include "world/world_state.hpp"

namespace pursuit::world {

/// Which fields of a robot at `seer` see a robot at `target` (bus::FieldBits; 0 = unseen).
/// Inclusive edges (1e-9 slack): exactly at a range or exactly on the half angle is seen. Obstacles block both
/// fields; robots do not block.
uint8_t seen_fields(const WorldParams& params, const bus::Pose& seer, const bus::Point& target);

/// Fills `obs` with what robot `slot` perceives now: percepts of every robot seen (slot order),
/// nearest wall distance and angle, free distance ahead. Leaves the other fields alone.
void sense(const WorldParams& params, const WorldState& state, int slot, bus::Observation* obs);

/// What the world, not the physics, decides about an observation.
struct ObservationContext {
  uint64_t experiment_id = 0;
  bool evaluation = false;
  uint8_t escapee_strategy = 0;
  uint32_t training_round = 0;  // see bus::Observation::training_round
  uint32_t eval_index = 0;
};

/// The whole observation of robot `slot` for the current cycle: identity, pose, speed, percepts,
/// walls, contacts and round flags (round_over, captured, captor from the state).
void build_observation(const WorldParams& params, const WorldState& state, int slot,
                       const ObservationContext& context, bus::Observation* obs);

}  // namespace pursuit::world
