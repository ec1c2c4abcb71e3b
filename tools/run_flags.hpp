#pragma once
// The flags of `pursuit run`, shared by `pursuit slurm-run` (the same experiment, placed by Slurm):
// registration, and what they make of the config and the run folder.

#include <CLI/CLI.hpp>

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "tools/config.hpp"
#include "tools/experiment.hpp"
#include "tools/profiles.hpp"

namespace pursuit::tools {

/// What `pursuit run`'s flags hold; -1 or "" = not given.
struct RunFlags {
  std::string config_path = kDefaultProfile;
  std::string mode;
  int64_t rounds = -1;
  int64_t seed = -1;
  std::string out;
  std::vector<std::string> sets;
  bool no_advanced = false;
  bool no_formation = false;
  std::string escapee;
  int64_t chasers = -1;
  std::vector<std::string> loss, delay, dup;
  std::string qtable_dir;
  bool fresh = false;
  int64_t eval_rounds = -1;
  int64_t domain = -1;
  bool no_progress = false;
  bool no_plot = false;
  std::string record = "eval";
  bool open = false;  // with --view: open the page with xdg-open
  CLI::Option* view = nullptr;
  std::string view_port;
  std::string security;  // DDS-Security folder for every process; "": security.dir of the config
  std::vector<std::pair<CLI::Option*, const int64_t*>> counts;  // flags that must not be negative
};

/// Registers every `pursuit run` flag on `sub`, into `f` (which must outlive the parse).
void add_run_flags(CLI::App& sub, RunFlags& f);
/// The effective config of the flags (file, then flags as overrides, then --set); throws
/// ConfigError naming the culprit. The domain is not chosen here.
ExperimentConfig run_flags_config(const RunFlags& f);
/// The run folder and view options of the flags; refuses an --out that holds results (no --fresh).
RunOptions run_flags_options(const RunFlags& f, const ExperimentConfig& config);

}  // namespace pursuit::tools
