// Fuzz target: a sweep file. A SweepError (the documented one-line error) is a fine answer;
// anything else that escapes, a crash, a sanitizer report or a hang (libFuzzer -timeout) is a
// finding. An accepted sweep has conditions with distinct names and plans one run per condition
// and seed.

#include <cstdint>
#include <set>
#include <string>

#include "tests/fuzz/fuzz_check.hpp"
#include "tools/sweep.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  using namespace pursuit;
  using fuzz::require;
  const std::string text(reinterpret_cast<const char*>(data), size);
  tools::SweepSpec spec;
  try {
    spec = tools::parse_sweep(text, "fuzz.toml", "/nonexistent-sweep-dir");
  } catch (const tools::SweepError&) {
    return 0;
  }
  require(!spec.conditions.empty(), "an accepted sweep has no condition");
  require(!spec.seeds.empty(), "an accepted sweep has no seed");
  std::set<std::string> names;
  for (const tools::SweepCondition& c : spec.conditions) {
    require(names.insert(c.name).second, "two conditions of an accepted sweep share a name");
  }
  const auto runs = tools::plan_runs(spec, "/nonexistent-sweep-out", "pursuit");
  require(runs.size() == spec.conditions.size() * spec.seeds.size(), "plan_runs misses runs");
  return 0;
}
