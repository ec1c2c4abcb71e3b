#pragma once
// The chaser's state set (the paper's Section III.B): the continuous percepts a chaser has, cut
// into a small grid so that tabular Q-learning converges in 1,000-10,000 rounds. The state index is
// the mixed-radix number of the per-dimension bins; the grid's layout is hashed into a signature
// that every Q-table file carries, so a table is never read against a different grid.

#include <array>
#include <cstdint>

#include "agents/chaser_params.hpp"
#include "bus/geometry.hpp"

namespace pursuit::agents {

/// Where this chaser's knowledge of the escapee comes from this cycle.
enum class TargetKnowledge : uint8_t {
  kSeen = 0,      // in its own far or near field
  kReported = 1,  // only through teammates' reports (fused estimate)
  kUnknown = 2,   // nobody sees it
};

/// The continuous facts one state is cut from; ChaserNode derives them from its observation, the
/// fused escapee estimate and the nearest teammate's forecast. Angles are in the chaser's frame.
struct StateFacts {
  TargetKnowledge target = TargetKnowledge::kUnknown;
  double target_distance = 0.0;  // with target != kUnknown
  double target_angle = 0.0;
  bool mate_known = false;     // a teammate exists and is tracked
  double mate_distance = 0.0;  // the nearest teammate
  double mate_angle = 0.0;
  bool mate_heading_known = false;   // the teammate's expected heading and the escapee are known
  double mate_heading_offset = 0.0;  // its expected heading minus its bearing to the escapee
  double wall_distance = 0.0;
  double wall_angle = 0.0;
  // Optional features (StateLayout::spread / mate_speed / escapee_wall).
  bool slot_known = false;    // the escapee and at least one teammate are placed
  double slot_offset = 0.0;   // formation.hpp slot_offset: CCW angle to the evenly spread slot
  bool mate_speed_known = false;
  double mate_speed = 0.0;    // the nearest teammate's expected speed (units per cycle)
  bool target_position_known = false;
  bus::Point target_position;  // the escapee estimate, global
  bus::Point own_position;     // own global x, y
};

/// The grid's bin edges and sector counts (from ChaserParams).
struct StateLayout {
  double target_near = 40.0;
  double target_far = 120.0;
  uint32_t target_sectors = 8;
  double mate_near = 60.0;
  uint32_t mate_sectors = 4;
  double wall_near = 30.0;
  bool spread = false;        // + on slot / slot to the left / slot to the right around the escapee
  double slot_tolerance = bus::deg(30.0);  // "on slot" within this
  bool mate_speed = false;    // + nearest teammate moving / not
  double mate_moving = 1.25;  // expected speed above which it moves (a quarter of own_speed)
  bool escapee_wall = false;  // + escapee free / near one wall / in a corner
  double escapee_wall_near = 60.0;
  double arena_width = 600.0;
  double arena_height = 600.0;
  uint32_t position_cells = 1;  // + own x and y, each in this many cells (1 = off)

  /// The layout a chaser with these params uses.
  static StateLayout from(const ChaserParams& params);
};

/// The grid's dimensions, in mixed-radix order (the first varies slowest).
enum class Dim : uint8_t {
  kTarget = 0,      // seen / reported / unknown
  kTargetDistance,  // near / middle / far (0 when unknown)
  kTargetAngle,     // sector, 0 = straight ahead (0 when unknown)
  kMateDistance,    // near / far-or-none
  kMateAngle,       // sector, 0 = straight ahead (0 when none)
  kMateHeading,     // expected heading toward the escapee (within 90 deg) or not
  kWall,            // free / near ahead / near behind
  // Optional dimensions: 1 bin (no effect on the index or the signature) unless enabled.
  kSpread,          // on slot / slot CCW / slot CW (0 when unknown)
  kMateSpeed,       // nearest teammate expected to move / not (1 when unknown)
  kEscapeeWall,     // escapee free / near one arena wall / near two (a corner); 0 when unknown
  kPositionX,       // own x cell (the paper's "robot's x, y coordinate")
  kPositionY,       // own y cell
};
constexpr int kBaseDimCount = 7;  // the original grid
constexpr int kDimCount = 12;

/// Turns StateFacts into a state index in [0, state_count()).
class Discretizer {
 public:
  /// A discretiser over `layout`.
  explicit Discretizer(const StateLayout& layout);

  /// Number of states of the grid.
  uint32_t state_count() const { return state_count_; }
  /// Bins per dimension.
  const std::array<uint32_t, kDimCount>& radix() const { return radix_; }
  /// The bin of every dimension (non-finite inputs fall into bin 0 of their dimension).
  std::array<uint32_t, kDimCount> bins(const StateFacts& facts) const;
  /// The mixed-radix state index of `facts`.
  uint32_t index(const StateFacts& facts) const;
  /// 64-bit FNV-1a hash of the layout (dimensions, bin edges) and the action count.
  uint64_t signature(uint32_t action_count) const;

 private:
  StateLayout layout_;
  std::array<uint32_t, kDimCount> radix_{};
  uint32_t state_count_ = 1;
};

/// The sector (of `sectors` equal ones, sector 0 centred on angle 0, counting CCW) holding `angle`.
uint32_t angle_sector(double angle, uint32_t sectors);

}  // namespace pursuit::agents
