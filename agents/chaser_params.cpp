#include "agents/chaser_params.hpp"

#include <sstream>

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

// "" or the one-line message for a reading key whose value is not one of `names`.
template <std::size_t N>
std::string check_name(const char* key, const std::string& value, const char* const (&names)[N]) {
  if (find_name(value, names) >= 0) return "";
  std::string list;
  for (std::size_t i = 0; i < N; ++i) list += std::string(i ? ", " : "") + names[i];
  return std::string("chaser.") + key + " (\"" + value + "\") must be one of " + list;
}

}  // namespace

HuntingReading ChaserParams::hunting_reading() const {
  const int i = find_name(hunting, kHuntingNames);
  return static_cast<HuntingReading>(i < 0 ? 0 : i);
}
SearchReading ChaserParams::search_reading() const {
  const int i = find_name(search_turn, kSearchNames);
  return static_cast<SearchReading>(i < 0 ? 0 : i);
}
CloseReading ChaserParams::close_reading() const {
  const int i = find_name(close_reward, kCloseNames);
  return static_cast<CloseReading>(i < 0 ? 0 : i);
}
TeamVictoryReading ChaserParams::team_victory_kind() const {
  const int i = find_name(team_victory_reading, kTeamVictoryNames);
  return static_cast<TeamVictoryReading>(i < 0 ? 0 : i);
}

FormationReading ChaserParams::formation_reading() const {
  if (cooperation.formation == "own") return FormationReading::kOwn;
  if (cooperation.formation == "slot") return FormationReading::kSlot;
  return FormationReading::kTeam;
}

std::string ChaserParams::check() const {
  for (const std::string& e :
       {check_name("hunting", hunting, kHuntingNames),
        check_name("search_turn", search_turn, kSearchNames),
        check_name("close_reward", close_reward, kCloseNames),
        check_name("team_victory_reading", team_victory_reading, kTeamVictoryNames)}) {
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
  if (out.tellp() == 0) return cooperation.check();
  return out.str();
}

}  // namespace pursuit::agents
