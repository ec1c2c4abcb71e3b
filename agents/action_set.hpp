#pragma once
// The chaser's action set (the paper's Section III.A): the seven simple moves, and with the
// Advanced Action Set two macro-actions (options in SMDP terms) that run over several decision
// cycles: HUNTING goes along the escapee's direction for macro_length cycles, SEARCHING turns the
// head for up to macro_length cycles and ends early once the escapee is seen or reported.

#include <cstdint>

#include "agents/chaser_params.hpp"
#include "bus/geometry.hpp"
#include "bus/messages.hpp"

namespace pursuit::agents {

/// Action indices 0..6 are the simple moves (bus::Move); the macros follow.
constexpr uint32_t kHunting = 7;
constexpr uint32_t kSearching = 8;
constexpr uint32_t kMaxActions = 9;

/// Which actions exist and which are available in a state.
class ActionSet {
 public:
  /// The simple set, plus hunting and searching when `advanced`.
  explicit ActionSet(bool advanced) : advanced_(advanced) {}

  /// 7 or 9.
  uint32_t count() const {
    return advanced_ ? kMaxActions : static_cast<uint32_t>(bus::kSimpleMoveCount);
  }
  /// True for hunting and searching.
  static bool is_macro(uint32_t action) { return action == kHunting || action == kSearching; }
  /// Bit a set when action a may be chosen: hunting needs the escapee's position known (seen or
  /// reported), searching needs it unknown; simple moves are always available.
  uint32_t mask(bool target_known) const;
  /// A short name for logs and tests ("forward", ..., "hunting", "searching").
  static const char* name(uint32_t action);

 private:
  bool advanced_ = true;
};

/// What a macro needs to know each cycle.
struct MacroInput {
  bus::Pose pose;             // own global pose
  bool target_known = false;  // a position of the escapee exists (possibly from an earlier cycle)
  bus::Point target;          // its latest known global position
  bool target_fresh = false;  // seen by this chaser or reported by a teammate this cycle
};

/// The geometry of hunting, from ChaserParams.
struct HuntingParams {
  uint32_t macro_length = 5;
  double align = 0.0;           // radians: turn when off by more than this (half a turn step)
  double back_distance = 40.0;  // reverse onto an escapee behind and closer than this

  /// Hunting as configured.
  static HuntingParams from(const ChaserParams& params);
};

/// The one simple move hunting makes toward `target` from `pose`: turn toward its bearing when off
/// by more than `align`, else forward; when it is behind (beyond 135 deg) and close, back onto it
/// along the nearest backward direction (backward beyond 157.5 deg, else left-back or right-back).
bus::Move hunting_move(const HuntingParams& params, const bus::Pose& pose,
                       const bus::Point& target);

/// One running macro-action.
class MacroRunner {
 public:
  /// A runner with hunting geometry `params`.
  explicit MacroRunner(const HuntingParams& params) : params_(params) {}

  /// Starts macro `action` (kHunting or kSearching) this cycle; call next() for its first move.
  void start(uint32_t action, const MacroInput& in);
  /// Stops it (round over).
  void cancel() { action_ = 0; }
  /// True while a macro runs.
  bool active() const { return action_ != 0; }
  /// The macro running (kHunting / kSearching), or 0.
  uint32_t action() const { return action_; }
  /// Cycles (moves) made so far.
  uint32_t cycles() const { return cycles_; }
  /// The macro's move for this cycle; false when it has ended (duration reached, or a search found
  /// the escapee), in which case the chaser decides anew this cycle and the runner is idle.
  bool next(const MacroInput& in, bus::Move* move);

 private:
  HuntingParams params_;
  uint32_t action_ = 0;
  uint32_t cycles_ = 0;
  bool turn_left_ = true;  // searching's turn direction, toward where the escapee was last
};

}  // namespace pursuit::agents
