// Fuzz target: an experiment file with --set overrides. Input: the TOML text, then optionally a NUL
// byte and one KEY=VALUE override per line. A ConfigError (the documented one-line error) is a fine
// answer; anything else that escapes, a crash, a sanitizer report or a hang (libFuzzer -timeout) is
// a finding. An accepted config must be a fixed point of its canonical text, and the size check
// must agree with what the experiment sample carries (a config over 16 KB once hung a run).

#include <cstdint>
#include <string>
#include <vector>

#include "bus/dds/convert.hpp"
#include "tests/fuzz/fuzz_check.hpp"
#include "tools/config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  using namespace pursuit;
  using fuzz::require;
  const std::string input(reinterpret_cast<const char*>(data), size);
  const std::size_t split = input.find('\0');
  const std::string text = input.substr(0, split);
  std::vector<std::string> overrides;
  if (split != std::string::npos) {
    std::size_t from = split + 1;
    while (from <= input.size()) {
      std::size_t end = input.find('\n', from);
      if (end == std::string::npos) end = input.size();
      overrides.push_back(input.substr(from, end - from));
      from = end + 1;
    }
  }

  tools::ExperimentConfig config;
  try {
    config = tools::parse_config(text, "fuzz.toml", tools::as_sets(overrides));
  } catch (const tools::ConfigError&) {
    return 0;
  }
  const std::string canonical = tools::to_toml(config);
  tools::ExperimentConfig again;
  try {
    again = tools::parse_config(canonical, "canonical.toml");
  } catch (const tools::ConfigError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    require(false, "the canonical text of an accepted config is rejected");
  }
  require(tools::to_toml(again) == canonical, "canonical text is not a fixed point");

  bool fits = true;
  try {
    tools::check_config_size(config, "fuzz.toml");
  } catch (const tools::ConfigError&) {
    fits = false;
  }
  bus::Experiment sample{tools::experiment_id(canonical), canonical};
  wire::Experiment out;
  require(bus::to_wire(sample, &out).empty() == fits,
          "check_config_size and the experiment sample's bound disagree");
  return 0;
}
