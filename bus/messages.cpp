#include "bus/messages.hpp"

#include <array>

namespace pursuit::bus {
namespace {
constexpr std::array<const char*, kTopicCount> kKindNames = {
    "experiment", "status", "obs", "report", "action", "state", "round", "control", "human"};
}  // namespace

const char* topic_kind_name(Topic topic) { return kKindNames[static_cast<int>(topic)]; }

std::string topic_name(Topic topic, int32_t robot_id) {
  std::string name = std::string("pursuit/") + topic_kind_name(topic);
  if (topic == Topic::kObservation || topic == Topic::kReport || topic == Topic::kAction) {
    name += "/" + std::to_string(robot_id);
  }
  return name;
}

bool parse_command(const std::string& word, Command* out) {
  static const struct {
    const char* word;
    Command command;
  } kWords[] = {{"run", Command::kRun},         {"stop", Command::kStop},
                {"pause", Command::kPause},     {"resume", Command::kResume},
                {"save", Command::kSave},       {"strategy", Command::kEscapeeStrategy},
                {"sleep", Command::kSleepTime}, {"step", Command::kStep}};
  for (const auto& w : kWords) {
    if (word == w.word) {
      *out = w.command;
      return true;
    }
  }
  return false;
}

bool parse_escapee_strategy(const std::string& name, EscapeeStrategy* out) {
  if (name == "back") {
    *out = EscapeeStrategy::kBack;
  } else if (name == "random") {
    *out = EscapeeStrategy::kRandom;
  } else if (name == "human") {
    *out = EscapeeStrategy::kHuman;
  } else {
    return false;
  }
  return true;
}

const char* escapee_strategy_name(EscapeeStrategy strategy) {
  switch (strategy) {
    case EscapeeStrategy::kBack: return "back";
    case EscapeeStrategy::kRandom: return "random";
    case EscapeeStrategy::kHuman: return "human";
  }
  return "unknown";
}

bool parse_topic_kind(const std::string& name, Topic* out) {
  for (int i = 0; i < kTopicCount; ++i) {
    if (name == kKindNames[i]) {
      *out = static_cast<Topic>(i);
      return true;
    }
  }
  if (name == "observation") {
    *out = Topic::kObservation;
    return true;
  }
  return false;
}

}  // namespace pursuit::bus
