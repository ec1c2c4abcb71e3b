// pursuit: the user's entry point. `pursuit run` is the main job (a local distributed experiment);
// sweep, bench, ctl, human, view and config are the rest of the control surface.

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include "tools/app.hpp"
#include "tools/commands.hpp"
#include "tools/suggest.hpp"

namespace {

// After a parse error: "did you mean" for a mistyped subcommand or flag of the subcommand given.
void suggest_for(CLI::App& app, int argc, char** argv) {
  using pursuit::tools::nearest_word;
  if (argc < 2 || argv[1][0] == '-') return;
  std::vector<std::string> names;
  CLI::App* chosen = nullptr;
  for (CLI::App* sub : app.get_subcommands({})) {
    names.push_back(sub->get_name());
    if (sub->get_name() == argv[1]) chosen = sub;
  }
  if (!chosen) {
    const std::string n = nearest_word(argv[1], names);
    if (!n.empty()) std::fprintf(stderr, "pursuit: unknown command %s (did you mean %s?)\n", argv[1], n.c_str());
    return;
  }
  std::vector<std::string> flags;
  for (const CLI::Option* o : chosen->get_options()) {
    for (const std::string& l : o->get_lnames()) flags.push_back("--" + l);
  }
  for (int i = 2; i < argc; ++i) {
    std::string a = argv[i];
    if (a.rfind("--", 0) != 0) continue;
    a = a.substr(0, a.find('='));
    if (std::find(flags.begin(), flags.end(), a) != flags.end()) continue;
    const std::string n = nearest_word(a, flags);
    if (!n.empty()) std::fprintf(stderr, "pursuit %s: unknown flag %s (did you mean %s?)\n", argv[1], a.c_str(), n.c_str());
  }
}

}  // namespace

int main(int argc, char** argv) {
  using namespace pursuit::tools;
  CLI::App app{"pursuit: multi-robot cooperative pursuit over Fast DDS (after Li, Zhang and Yuan)"};
  app.require_subcommand(1);
  app.option_defaults()->always_capture_default();  // --help shows every flag's default
  std::map<CLI::App*, Command> commands;
  auto add = [&](const char* name, const char* help, Command (*make)(CLI::App&)) {
    CLI::App* sub = app.add_subcommand(name, help);
    commands[sub] = make(*sub);
  };
  add("run", "run an experiment: world, chasers and escapee (distributed or in-process)", add_run_command);
  add("sweep", "run a grid of experiments over config keys and seeds, J at a time or as a Slurm array", add_sweep_command);
  add("slurm-run", "run one distributed experiment as one Slurm job (world on the first node, robots as tasks)",
      add_slurm_run_command);
  add("bench", "measure decision cycles/s and memory against a bare Fast DDS baseline", add_bench_command);
  add("ctl", "control a running experiment: run|stop|pause|resume|save|strategy S|sleep MS", add_ctl_command);
  add("human", "steer the escapee with the arrow keys (escapee strategy human)", add_human_command);
  add("view", "watch and steer a running experiment: a web page on 127.0.0.1 (--tty: in the terminal)", add_view_command);
  add("replay", "replay a run's recording in the web page (play, step, scrub), or --export it as a GIF", add_replay_command);
  add("config", "print the effective config, or every key with its default", add_config_command);
  add("security", "init DIR: the DDS-Security folder (CA, governance, certificates, permissions)",
      add_security_command);
  add("shm-clean", "remove the Fast DDS files in /dev/shm that processes gone from this host left", add_shm_clean_command);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    suggest_for(app, argc, argv);
    return app.exit(e);
  }
  setup_logging("pursuit");
  try {
    for (auto& [sub, run] : commands) {
      if (sub->parsed()) return run();
    }
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return EXIT_FAILURE;
  }
  return EXIT_FAILURE;
}
