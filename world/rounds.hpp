#pragma once
// Rounds: seeded start positions and the paper's Environment-area statistics (Round, Caught,
// Rate, Used Steps).

#include <cstdint>
#include <string>

#include "bus/random.hpp"
#include "world/world_params.hpp"
#include "world/world_state.hpp"

namespace pursuit::world {

/// Least clearance, at a round's start, between a robot and any wall, obstacle or other robot,
/// so that no round starts with a contact.
constexpr double kStartClearance = 1.0;

/// The start-position stream of training round `round`.
inline bus::Rng training_start_rng(uint64_t seed, uint32_t round) {
  return bus::Rng::split(seed, bus::Stream::kStartPositions, {round});
}

/// The start-position stream of evaluation round `index` (0-based) at the checkpoint after
/// training round `checkpoint`.
inline bus::Rng evaluation_start_rng(uint64_t seed, uint32_t checkpoint, uint32_t index) {
  return bus::Rng::split(seed, bus::Stream::kEvalPositions, {checkpoint, index});
}

/// Resets `state` to cycle 0 of round `round` with params.chasers chasers placed from `rng`:
/// inside the arena, outside obstacles, apart from each other, every chaser at least
/// min_start_separation from the escapee, headings uniform. Returns false if no such placement
/// was found within a bounded number of draws (a map too crowded for its robots).
bool start_round(const WorldParams& params, WorldState& state, uint32_t round, bus::Rng rng);
/// Why start_round found no room, naming every key that takes room.
std::string no_room_text(const WorldParams& params);

/// Counts of finished rounds, as the paper's Environment area shows them.
struct RoundStats {
  uint32_t rounds = 0;
  uint32_t captures = 0;
  uint32_t last_capture_cycles = 0;  // "Used Steps": cycles of the most recent capture

  /// Adds one finished round.
  void record(bool captured, uint32_t cycles) {
    rounds++;
    if (captured) {
      captures++;
      last_capture_cycles = cycles;
    }
  }
  /// Captures per round, 0 before any round.
  double capture_rate() const { return rounds == 0 ? 0.0 : static_cast<double>(captures) / rounds; }
};

}  // namespace pursuit::world
