#include "world/run_params.hpp"

#include "bus/messages.hpp"
#include "bus/params.hpp"

namespace pursuit::world {

std::string WorldRunParams::check() const {
  bus::EscapeeStrategy s;
  if (!bus::parse_escapee_strategy(escapee_strategy, &s)) {
    return "run.escapee_strategy = \"" + escapee_strategy + "\": expected back, random or human";
  }
  if (on_robot_lost != "degrade" && on_robot_lost != "stop" && on_robot_lost != "ignore") {
    return "run.on_robot_lost = \"" + on_robot_lost + "\": expected degrade, stop or ignore";
  }
  if (std::string err = bus::check_ranges(*this, "run"); !err.empty()) return err;
  // Checkpoints: positive integers, strictly increasing, separated by commas (spaces allowed).
  uint64_t previous = 0;
  std::size_t i = 0;
  const std::string& c = checkpoints;
  auto skip_spaces = [&] {
    while (i < c.size() && (c[i] == ' ' || c[i] == '\t')) i++;
  };
  skip_spaces();
  if (i == c.size()) return "";
  while (true) {
    skip_spaces();
    uint64_t value = 0;
    const std::size_t begin = i;
    while (i < c.size() && c[i] >= '0' && c[i] <= '9' && value <= 0xffffffffULL) {
      value = value * 10 + static_cast<uint64_t>(c[i] - '0');
      i++;
    }
    if (i == begin || value == 0 || value > 0xffffffffULL) {
      return "run.checkpoints = \"" + c + "\": expected positive round numbers like \"100,500,1000\"";
    }
    if (value <= previous) {
      return "run.checkpoints = \"" + c + "\": rounds must be strictly increasing";
    }
    previous = value;
    skip_spaces();
    if (i == c.size()) return "";
    if (c[i] != ',') {
      return "run.checkpoints = \"" + c + "\": expected positive round numbers like \"100,500,1000\"";
    }
    i++;
  }
}

std::vector<uint32_t> WorldRunParams::checkpoint_rounds() const {
  std::vector<uint32_t> out;
  uint64_t value = 0;
  bool digits = false;
  for (char ch : checkpoints) {
    if (ch >= '0' && ch <= '9') {
      value = value * 10 + static_cast<uint64_t>(ch - '0');
      digits = true;
    } else if (ch == ',') {
      if (digits) out.push_back(static_cast<uint32_t>(value));
      value = 0;
      digits = false;
    }
  }
  if (digits) out.push_back(static_cast<uint32_t>(value));
  return out;
}

}  // namespace pursuit::world
