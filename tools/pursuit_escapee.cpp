// pursuit-escapee: the escapee (robot -1) as its own process over DDS. It needs only the domain:
// the experiment's config comes from the world on pursuit/experiment.

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include <cstdlib>

#include "agents/escapee_node.hpp"
#include "tools/app.hpp"

int main(int argc, char** argv) {
  using namespace pursuit;
  CLI::App app{"pursuit-escapee: the escapee robot (id -1) over Fast DDS"};
  int32_t domain = -1;
  std::string experiment = "0";
  std::string config_path;
  std::vector<std::string> sets;
  uint32_t join_timeout_ms = 60000;
  std::string log_file;
  app.add_option("--domain", domain, "DDS domain id (default: bus.domain of --config)");
  app.add_option("--experiment", experiment, "experiment id to join (0 = the first one seen)");
  app.add_option("--config", config_path, "experiment file, for the [bus] section before joining");
  app.add_option("--set", sets, "KEY=VALUE override of the [bus] section before joining");
  app.add_option("--join-timeout-ms", join_timeout_ms, "give up if no experiment is seen by then");
  app.add_option("--log", log_file, "also log to this file");
  CLI11_PARSE(app, argc, argv);
  tools::setup_logging("escapee", log_file);
  try {
    tools::ExperimentConfig local = tools::load_config(config_path, sets);
    bus::DdsOptions options = local.bus;
    if (domain >= 0) options.domain = domain;
    options.self_id = bus::kEscapeeId;
    bus::DdsBus dds(options);
    tools::stop_on_signals(&dds);
    const auto joined = tools::join_experiment(dds, tools::parse_experiment_id(experiment), join_timeout_ms);
    if (!joined) {
      if (tools::stop_signalled()) return 130;
      spdlog::error("no experiment seen on domain {} within {} ms", options.domain, join_timeout_ms);
      return EXIT_FAILURE;
    }
    spdlog::info("joined experiment {}", tools::format_experiment_id(joined->id));
    dds.set_faults(joined->config.faults);
    agents::EscapeeParams params = joined->config.escapee;
    agents::EscapeeNode node(dds, params, joined->id, joined->config.run.seed);
    node.start();
    dds.spin([&] { return node.finished(); });
    if (!node.error().empty()) {
      spdlog::error("{}", node.error());
      return EXIT_FAILURE;
    }
    if (!node.finished()) {
      spdlog::warn("stopped by signal before the experiment ended");
      return 130;
    }
    return EXIT_SUCCESS;
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return EXIT_FAILURE;
  }
}
