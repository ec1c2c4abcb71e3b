// pursuit-chaser --id N: one chaser as its own process over DDS. It needs only the domain: the
// experiment's config comes from the world on pursuit/experiment. Its Q-table file lives on this
// machine (--qtable-dir), loaded at start and saved atomically on save, every K rounds and at the end.

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include <cstdio>
#include <cstdlib>

#include "agents/chaser_node.hpp"
#include "tools/app.hpp"

int main(int argc, char** argv) {
  using namespace pursuit;
  CLI::App app{"pursuit-chaser: one chaser robot (id 1..n) over Fast DDS"};
  int32_t id = 0;
  tools::JoinFlags join;
  std::string qtable_dir;
  bool fresh = false;
  std::string log_file;
  app.add_option("--id", id, "chaser id, 1..n")->required()->check(CLI::Range(1, bus::kMaxChasers));
  join.add(app, false);
  app.add_option("--qtable-dir", qtable_dir, "folder of this chaser's Q-table file (default: run.qtable_dir)");
  app.add_flag("--fresh", fresh, "start a new Q-table; an old file is kept as a backup");
  app.add_option("--join-timeout-ms", join.join_timeout_ms, "give up if no experiment is seen by then");
  app.add_option("--log", log_file, "also log to this file");
  CLI11_PARSE(app, argc, argv);
  try {
    tools::setup_logging("chaser." + std::to_string(id), log_file);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());  // a --log that cannot be opened
    return EXIT_FAILURE;
  }
  try {
    bus::DdsBus dds(join.options(id));
    tools::stop_on_signals(&dds);
    int rc = EXIT_SUCCESS;
    const auto joined = tools::join_or_fail(dds, join, &rc);
    if (!joined) return rc;
    const tools::ExperimentConfig& config = joined->config;
    if (id > config.world.chasers) {
      spdlog::error("--id {}: the experiment has chasers 1..{}", id, config.world.chasers);
      return EXIT_FAILURE;
    }
    dds.set_faults(config.faults);
    const std::string dir = qtable_dir.empty() ? config.launch.qtable_dir : qtable_dir;
    agents::ChaserNode node(dds, id, config.chaser, config.world.chasers, joined->id, config.run.seed,
                            agents::QTableStore(dir, fresh || config.launch.fresh));
    node.set_faults(config.faults);
    node.set_world(joined->world);
    node.start();
    tools::spin_robot(dds, [&] { return node.finished(); });
    if (!node.error().empty()) return tools::decided_exit(EXIT_FAILURE);  // the node logged it
    if (!node.finished()) {
      // Stopped by a signal: keep what was learned.
      const std::string err = node.save();
      if (!err.empty()) {
        spdlog::error("{}", err);
        return tools::decided_exit(EXIT_FAILURE);
      }
      spdlog::warn("stopped by signal; Q-table saved");
      return tools::decided_exit(130);
    }
    if (tools::left_out_by_bus_settings(dds, node.rounds_done())) return tools::decided_exit(EXIT_FAILURE);
    return tools::decided_exit(EXIT_SUCCESS);
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return EXIT_FAILURE;
  }
}
