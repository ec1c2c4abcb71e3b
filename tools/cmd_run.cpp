// pursuit run: the main job. One experiment, distributed (a process per robot over DDS, default)
// or in-process (LocalBus), into one run folder.

#include <spdlog/spdlog.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <algorithm>
#include <ctime>
#include <filesystem>
#include <memory>
#include <utility>

#include "tools/commands.hpp"
#include "tools/experiment.hpp"
#include "tools/launcher.hpp"
#include "tools/profiles.hpp"
#include "tools/run_flags.hpp"
#include "tools/text.hpp"

namespace pursuit::tools {
namespace {

// -1 means "not given" inside RunFlags, so a negative value the user typed must be an error, not
// silently the default.
void check_counts(const RunFlags& f) {
  for (const auto& [option, value] : f.counts) {
    if (option->count() > 0 && *value < 0) {
      throw ConfigError(option->get_name() + " " + std::to_string(*value) + ": must be 0 or more");
    }
  }
}

// A count or seed as a person writes it: decimal digits, in range. (CLI11 alone reads "010" as
// octal 8, "0x10" as 16, and clamps 2^64 - 1 to 2^63 - 1, all silently.)
const CLI::Validator kDecimal(
    [](std::string& s) -> std::string {
      const std::size_t digits = s.size() - (!s.empty() && s[0] == '-' ? 1 : 0);
      if (digits == 0 || s.find_first_not_of("0123456789", s.size() - digits) != std::string::npos) {
        return "\"" + s + "\" is not a decimal integer";
      }
      if (digits > 1 && s[s.size() - digits] == '0') return "\"" + s + "\": no leading zeros (is it octal?)";
      const std::string kMax = "9223372036854775807";  // int64's largest
      if (digits > kMax.size() || (digits == kMax.size() && s.compare(s.size() - digits, digits, kMax) > 0)) {
        return "\"" + s + "\" is too large (at most " + kMax + ")";
      }
      return "";
    },
    "INT");
// A folder named on the command line: "" would silently mean the default.
const CLI::Validator kNonEmpty([](std::string& s) -> std::string { return s.empty() ? "must not be empty" : ""; },
                               "PATH");

std::string default_out(uint64_t seed) {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  localtime_r(&now, &tm);
  char buf[64];
  std::strftime(buf, sizeof buf, "%Y%m%d-%H%M%S", &tm);
  return "runs/" + std::string(buf) + "-" + std::to_string(seed);
}

}  // namespace

ExperimentConfig run_flags_config(const RunFlags& f) {
  check_counts(f);
  // Checked here, before any process starts: each would refuse it on its own, one log each.
  if (f.domain > 232) throw ConfigError("--domain " + std::to_string(f.domain) + ": must be 0..232 (a DDS domain id)");
  // Flags are overrides like any --set, applied after the file and in this order; an error about
  // one names the flag as typed.
  std::vector<Override> sets;
  auto flag = [&](const std::string& assignment, const std::string& typed) { sets.emplace_back(assignment, typed); };
  if (!f.mode.empty()) flag("run.mode=" + f.mode, "--mode " + f.mode);
  if (f.rounds >= 0) flag("run.rounds=" + std::to_string(f.rounds), "--rounds " + std::to_string(f.rounds));
  if (f.seed >= 0) flag("run.seed=" + std::to_string(f.seed), "--seed " + std::to_string(f.seed));
  if (f.no_advanced) flag("chaser.advanced=false", "--no-advanced");
  if (f.no_formation) flag("chaser.use_formation=false", "--no-formation");
  if (!f.escapee.empty()) flag("escapee.strategy=" + f.escapee, "--escapee " + f.escapee);
  if (f.chasers >= 0) flag("world.chasers=" + std::to_string(f.chasers), "--chasers " + std::to_string(f.chasers));
  if (!f.qtable_dir.empty()) flag("run.qtable_dir=" + toml_string(f.qtable_dir), "--qtable-dir " + f.qtable_dir);
  if (f.fresh) flag("run.fresh=true", "--fresh");
  if (f.eval_rounds >= 0) {
    flag("run.eval_rounds=" + std::to_string(f.eval_rounds), "--eval-rounds " + std::to_string(f.eval_rounds));
  }
  for (const Override& o : fault_flag_overrides(f.loss, f.delay, f.dup)) sets.push_back(o);
  sets.insert(sets.end(), f.sets.begin(), f.sets.end());
  ExperimentConfig config = load_config(f.config_path, sets);
  if (!f.security.empty()) config.security.dir = f.security;
  if (config.escapee.strategy == "human" && config.run.sleep_ms == 0) {
    // A person steers at keyboard speed; an unpaced world would run past their input.
    config.run.sleep_ms = 50;
    spdlog::info("escapee strategy human: pacing the world at run.sleep_ms = 50");
  }
  return config;
}

RunOptions run_flags_options(const RunFlags& f, const ExperimentConfig& config) {
  RunOptions options;
  options.out_dir = f.out.empty() ? default_out(config.run.seed) : f.out;
  check_out_dir(options.out_dir, config.launch.fresh);
  options.progress = !f.no_progress;
  options.plot = !f.no_plot;
  options.record = f.record;
  options.open_view = f.open;
  if (f.open && !(f.view && f.view->count() > 0)) throw ConfigError("--open: needs --view (the page to open)");
  if (f.view && f.view->count() > 0) {
    options.view = true;
    char* end = nullptr;
    const long port = f.view_port.empty() ? -1 : std::strtol(f.view_port.c_str(), &end, 10);
    if (!f.view_port.empty() && (*end != '\0' || port < 0 || port > 65535)) {
      throw ConfigError("--view " + f.view_port + ": expected a port 0..65535 (0: any free port)");
    }
    options.view_port = static_cast<int>(port);
  }
  return options;
}

namespace {

int run(const RunFlags& f) {
  ExperimentConfig config = run_flags_config(f);
  if (config.launch.mode == "distributed") {
    // A domain per run that no concurrent run on this machine holds (a lease held until this
    // process exits), so runs side by side never mix (experiment ids also guard that); the
    // config's own bus.domain if it is free, so a domain picked for a shared network is kept.
    config.bus.domain = run_domain(f.domain, config.bus.domain);
  }
  const RunOptions options = run_flags_options(f, config);
  const RunResult result = run_experiment(config, options);
  return result.exit_code;
}

}  // namespace

void add_run_flags(CLI::App& sub, RunFlags& fr) {
  RunFlags* f = &fr;
  sub.add_option("--config", f->config_path,
                 "experiment file (TOML), or a built-in profile: profile:paper (the default: the "
                 "readings that reproduce the paper's shape, examples/paper.toml) or profile:literal "
                 "(every key at its default, the literal reading)");
  sub.add_option("--mode", f->mode, "distributed (default: a process per robot over DDS) | inprocess")
      ->check(CLI::IsMember({"distributed", "inprocess"}));
  f->counts.emplace_back(sub.add_option("--rounds", f->rounds, "training rounds (run.rounds)")->check(kDecimal),
                         &f->rounds);
  f->counts.emplace_back(
      sub.add_option("--seed", f->seed, "seed of every random stream (run.seed)")->check(kDecimal), &f->seed);
  sub.add_option("--out", f->out,
                 "run folder (default runs/<time>-<seed>); one that already holds rounds.csv is refused "
                 "unless --fresh")
      ->check(kNonEmpty);
  sub.add_option("--set", f->sets, "KEY=VALUE: any config key (pursuit config --keys lists them)");
  sub.add_flag("--no-advanced", f->no_advanced, "simple action set only (chaser.advanced=false)");
  sub.add_flag("--no-formation", f->no_formation, "no formation reward (chaser.use_formation=false)");
  sub.add_option("--escapee", f->escapee, "escapee strategy")->check(CLI::IsMember({"back", "random", "human"}));
  f->counts.emplace_back(sub.add_option("--chasers", f->chasers, "number of chasers (world.chasers)")->check(kDecimal),
                         &f->chasers);
  sub.add_option("--loss", f->loss, "injected loss: KIND=P or KIND:FROM-TO=P (KIND obs|report|action|state)");
  sub.add_option("--delay", f->delay, "injected delay in cycles: KIND=C or KIND:FROM-TO=C");
  sub.add_option("--dup", f->dup, "injected duplication: KIND=P or KIND:FROM-TO=P");
  sub.add_option("--qtable-dir", f->qtable_dir, "folder of the Q-table files (run.qtable_dir)")->check(kNonEmpty);
  sub.add_flag("--fresh", f->fresh,
               "start new Q-tables (old files are kept as backups) and replace the results of --out");
  f->counts.emplace_back(
      sub.add_option("--eval-rounds", f->eval_rounds, "greedy evaluation rounds at each checkpoint (run.eval_rounds)")
          ->check(kDecimal),
      &f->eval_rounds);
  f->counts.emplace_back(sub.add_option("--domain", f->domain,
                                        "DDS domain id, 0..232 (default: bus.domain if no other run here holds it, "
                                        "else a random free one)")
                             ->check(kDecimal),
                         &f->domain);
  sub.add_flag("--no-progress", f->no_progress, "no progress line");
  sub.add_flag("--no-plot", f->no_plot, "do not draw capture_rate.png");
  sub.add_flag("--open", f->open, "with --view: open the page in the desktop's browser (xdg-open)");
  sub.add_option("--record", f->record,
                 "rounds kept cycle by cycle in recording.sqlite for pursuit replay: eval (default: the "
                 "evaluation rounds), all, none, every:K (training rounds K, 2K, ... and evaluation)");
  sub.add_option("--security", f->security,
                 "DDS-Security folder of `pursuit security init`: every process signs in with its own "
                 "identity (security.dir; default: off)");
  f->view = sub.add_option("--view", f->view_port,
                           "[PORT] also serve the web view of this run, in either mode (default port 8080 if free)")
                ->expected(0, 1);
}

Command add_run_command(CLI::App& sub) {
  auto f = std::make_shared<RunFlags>();
  add_run_flags(sub, *f);
  sub.footer("Defaults of every key: pursuit config --keys");
  return [f] { return run(*f); };
}

}  // namespace pursuit::tools
