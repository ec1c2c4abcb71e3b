#pragma once
// The experiment file (TOML): sections [world], [chaser], [escapee], [bus], [faults], [run] and
// [security]. Every
// value has a default; `--set KEY=VALUE` overrides any key; a bad file or value is one line that
// names the key. The effective config is written back as canonical TOML: that text is what the
// world publishes on pursuit/experiment, and its hash is the experiment id.

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "agents/chaser_params.hpp"
#include "agents/escapee_params.hpp"
#include "bus/dds/dds_options.hpp"
#include "bus/faults.hpp"
#include "world/run_params.hpp"
#include "world/world_params.hpp"
#include "world/world_params.hpp"

namespace pursuit::tools {

/// [run] keys that only the launcher and the robot processes use (the world's are WorldRunParams).
struct LaunchParams {
  std::string mode = "distributed";  // distributed | inprocess
  std::string qtable_dir = "qtables";
  bool fresh = false;
  uint32_t restarts = 3;  // distributed: times pursuit run restarts a robot process that crashed

  template <class V>
  void visit(V& v) {
    v("mode", mode, "distributed (one process per robot over DDS) | inprocess (LocalBus)");
    v("qtable_dir", qtable_dir, "folder of the chasers' Q-table files");
    v("fresh", fresh, "start new Q-tables (old files are kept as backups)");
    v("restarts", restarts,
      "distributed: how many times pursuit run restarts each robot process that crashed (it rejoins "
      "with its last saved Q-table)", 0u, 1000u);
  }
  std::string check() const;
};

/// Everything an experiment is made of.
struct ExperimentConfig {
  world::WorldParams world;
  agents::ChaserParams chaser;
  agents::EscapeeParams escapee;
  bus::DdsOptions bus;
  bus::FaultParams faults;
  world::WorldRunParams run;
  LaunchParams launch;
  /// [security]: per process (each machine keeps its folder where it likes), so it is read like
  /// any section but left out of the canonical text and of the experiment id.
  bus::SecurityOptions security;
};

/// A config error: its message is one line naming the file, key or flag.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// One `KEY=VALUE` override and what an error about it names: the flag the user typed (`--chasers
/// 99`, `--loss report=1.5`), or by default `--set KEY=VALUE`.
struct Override {
  Override(std::string a) : assignment(std::move(a)), origin("--set " + assignment) {}  // NOLINT: a --set
  Override(const char* a) : Override(std::string(a)) {}                                 // NOLINT: a --set
  Override(std::string a, std::string o) : assignment(std::move(a)), origin(std::move(o)) {}
  std::string assignment;
  std::string origin;
};

/// Parses TOML text (from a file or the experiment topic) over the defaults, then applies the
/// `KEY=VALUE` overrides in order, then checks every section. `origin` names the text in errors.
ExperimentConfig parse_config(const std::string& text, const std::string& origin,
                              const std::vector<Override>& overrides = {});
/// Reads and parses a file (empty path: defaults only; "profile:NAME": a built-in profile, see
/// tools/profiles.hpp).
ExperimentConfig load_config(const std::string& path, const std::vector<Override>& overrides = {});
/// `--set` assignments as overrides.
std::vector<Override> as_sets(const std::vector<std::string>& sets);
/// The whole effective config as canonical TOML (every key, fixed order, exact doubles).
std::string to_toml(const ExperimentConfig& config);
/// Throws ConfigError (naming `origin` and the limit) if the canonical text of `config` is larger
/// than one experiment sample carries (bus::kMaxConfigText).
void check_config_size(const ExperimentConfig& config, const std::string& origin);

/// The experiment id: a 64-bit hash of the canonical config text (the seed is part of it).
uint64_t experiment_id(const std::string& canonical_text);
/// Every key with its default and help, one per line ("world.far_range = 200  far field ...").
std::string describe_keys();

/// Fault flags: `--loss report=0.3`, `--delay report=2`, `--dup action=0.05`, or per link
/// `--loss report:1-2=0.5` (sender 1 to receiver 2). Returns the `--set` overrides they stand for.
std::vector<Override> fault_flag_overrides(const std::vector<std::string>& loss,
                                              const std::vector<std::string>& delay,
                                              const std::vector<std::string>& dup);

/// FNV-1a 64 over bytes.
uint64_t fnv1a64(const void* data, std::size_t size, uint64_t h = 0xcbf29ce484222325ULL);

}  // namespace pursuit::tools
