#include "agents/chaser_params.hpp"

#include <sstream>

#include "agents/action_set.hpp"
#include "agents/discretizer.hpp"
#include "bus/params.hpp"

namespace pursuit::agents {

namespace {

// The index of `value` in `names`, or -1.
template <std::size_t N>
int find_name(const std::string& value, const char* const (&names)[N]) {
  for (std::size_t i = 0; i < N; ++i) {
    if (value == names[i]) return static_cast<int>(i);
  }
  return -1;
}

constexpr const char* kHuntingNames[] = {"bearing", "steer", "intercept"};
constexpr const char* kSearchNames[] = {"last_seen", "left"};
constexpr const char* kCloseNames[] = {"delta", "proximity"};
constexpr const char* kTeamVictoryNames[] = {"falloff", "literal"};
constexpr const char* kFormationNames[] = {"team", "own", "slot"};  // cooperation.formation

// The enum value at `value`'s index in `names` (its first value if `value` is none of them).
template <class E, std::size_t N>
E reading_of(const std::string& value, const char* const (&names)[N]) {
  const int i = find_name(value, names);
  return static_cast<E>(i < 0 ? 0 : i);
}

// "" or the one-line message for a reading key whose value is not one of `names`.
template <std::size_t N>
std::string check_name(const char* key, const std::string& value, const char* const (&names)[N]) {
  if (find_name(value, names) >= 0) return "";
  std::string list;
  for (std::size_t i = 0; i < N; ++i) list += std::string(i ? ", " : "") + names[i];
  return std::string("chaser.") + key + " (\"" + value + "\") must be one of " + list;
}

}  // namespace

ChaserReadings ChaserParams::readings() const {
  ChaserReadings r;
  r.hunting = reading_of<HuntingReading>(hunting, kHuntingNames);
  r.search = reading_of<SearchReading>(search_turn, kSearchNames);
  r.close = reading_of<CloseReading>(close_reward, kCloseNames);
  r.team_victory = reading_of<TeamVictoryReading>(team_victory_reading, kTeamVictoryNames);
  r.formation = reading_of<FormationReading>(cooperation.formation, kFormationNames);
  return r;
}

std::string ChaserParams::check() const {
  if (std::string err = bus::check_ranges(*this, "chaser"); !err.empty()) return err;
  for (const std::string& e :
       {check_name("hunting", hunting, kHuntingNames),
        check_name("search_turn", search_turn, kSearchNames),
        check_name("close_reward", close_reward, kCloseNames),
        check_name("team_victory_reading", team_victory_reading, kTeamVictoryNames),
        check_name("formation", cooperation.formation, kFormationNames)}) {
    if (!e.empty()) return e;
  }
  std::ostringstream out;
  if (exploration_schedule != "rounds" && exploration_schedule != "run") {
    out << "chaser.exploration_schedule (\"" << exploration_schedule
        << "\") must be \"rounds\" or \"run\"";
  } else if (exploration != "softmax" && exploration != "epsilon") {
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
  if (out.tellp() == 0) {
    // The state features multiply: a table too large to hold is one line here, not an
    // out-of-memory error when the chasers start.
    const Discretizer discretizer(StateLayout::from(*this));
    uint64_t states = 1;
    for (const uint32_t r : discretizer.radix()) states *= r;
    const uint64_t entries = states * ActionSet(advanced).count();
    if (entries > kMaxQTableEntries) {
      out << "chaser: the state features (target_sectors " << target_sectors << ", mate_sectors " << mate_sectors
          << ", state_position " << state_position << ", state_spread/state_mate_speed/state_escapee_wall) make "
          << states << " states, a Q-table of " << entries << " values; at most " << kMaxQTableEntries
          << " (1 GiB): use fewer sectors or features";
      return out.str();
    }
    return cooperation.check();
  }
  return out.str();
}

}  // namespace pursuit::agents
