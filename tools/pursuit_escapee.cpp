// pursuit-escapee: the escapee (robot -1) as its own process over DDS. It needs only the domain:
// the experiment's config comes from the world on pursuit/experiment.

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include <cstdio>
#include <cstdlib>

#include "agents/escapee_node.hpp"
#include "tools/app.hpp"

int main(int argc, char** argv) {
  using namespace pursuit;
  CLI::App app{"pursuit-escapee: the escapee robot (id -1) over Fast DDS"};
  tools::JoinFlags join;
  std::string log_file;
  join.add(app, false);
  app.add_option("--join-timeout-ms", join.join_timeout_ms, "give up if no experiment is seen by then");
  app.add_option("--log", log_file, "also log to this file");
  CLI11_PARSE(app, argc, argv);
  try {
    tools::setup_logging("escapee", log_file);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());  // a --log that cannot be opened
    return EXIT_FAILURE;
  }
  try {
    bus::DdsBus dds(join.options(bus::kEscapeeId));
    tools::stop_on_signals(&dds);
    int rc = EXIT_SUCCESS;
    const auto joined = tools::join_or_fail(dds, join, &rc);
    if (!joined) return rc;
    dds.set_faults(joined->config.faults);
    agents::EscapeeParams params = joined->config.escapee;
    agents::EscapeeNode node(dds, params, joined->id, joined->config.run.seed);
    node.set_world(joined->world);
    node.start();
    tools::spin_robot(dds, [&] { return node.finished(); });
    if (!node.error().empty()) return tools::decided_exit(EXIT_FAILURE);  // the node logged it
    if (!node.finished()) {
      spdlog::warn("stopped by signal before the experiment ended");
      return tools::decided_exit(130);
    }
    if (tools::left_out_by_bus_settings(dds, node.rounds_done())) return tools::decided_exit(EXIT_FAILURE);
    return tools::decided_exit(EXIT_SUCCESS);
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return EXIT_FAILURE;
  }
}
