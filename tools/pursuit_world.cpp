// pursuit-world: the referee process. Publishes the experiment, waits for every robot, runs the
// lockstep rounds over DDS, and writes rounds.csv and summary.json into --out.

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <optional>

#include "tools/app.hpp"
#include "tools/experiment.hpp"
#include "tools/launcher.hpp"
#include "tools/recording.hpp"
#include "tools/results.hpp"
#include "world/world_node.hpp"

int main(int argc, char** argv) {
  using namespace pursuit;
  CLI::App app{"pursuit-world: the world process (physics, sensing, capture, rounds) over Fast DDS"};
  std::string config_path;
  std::vector<std::string> sets;
  int32_t domain = -1;
  std::string out = ".";
  std::string log_file;
  std::string record = "eval";
  std::string security_dir;
  bool fresh = false;
  bool out_held = false;
  app.add_option("--config", config_path, "experiment file (TOML); default: every default");
  app.add_option("--set", sets, "KEY=VALUE override of any config key");
  app.add_option("--domain", domain, "DDS domain id, 0..232 (overrides bus.domain)")->check(CLI::Range(0, 232));
  app.add_option("--out", out, "folder for rounds.csv and summary.json; one that already holds rounds.csv is refused "
                 "unless --fresh");
  app.add_flag("--fresh", fresh, "replace the results of an earlier run in --out (as run.fresh = true does)");
  // Given by pursuit run, slurm-run and sweeps, which hold --out (.pursuit.lock) for the run.
  app.add_flag("--out-held", out_held, "--out is held and cleared by the launcher")->group("");
  app.add_option("--log", log_file, "also log to this file");
  app.add_option("--record", record, "rounds kept in --out/recording.sqlite: eval (default), all, none, every:K");
  tools::add_security_flag(app, &security_dir);
  CLI11_PARSE(app, argc, argv);
  try {
    tools::setup_logging("world", log_file);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());  // a --log that cannot be opened
    return EXIT_FAILURE;
  }
  try {
    std::vector<tools::Override> overrides = tools::as_sets(sets);
    if (domain >= 0) overrides.emplace_back("bus.domain=" + std::to_string(domain), "--domain " + std::to_string(domain));
    tools::ExperimentConfig config = tools::load_config(config_path, overrides);
    const std::string text = tools::to_toml(config);
    const uint64_t id = tools::experiment_id(text);
    std::string why;
    const std::optional<tools::RecordPolicy> policy = tools::RecordPolicy::parse(record, &why);
    if (!policy) throw tools::ConfigError("--record: " + why);
    // By hand (the world on its own machine), a second run into a folder must not truncate the
    // first's results, and no other run or world may write into it while this one does; under
    // pursuit run (--out-held) the launcher cleared the folder and holds it for the run.
    std::optional<tools::FolderHold> hold;
    if (!out_held) {
      try {
        hold.emplace(out);
      } catch (const std::runtime_error& e) {
        throw tools::ConfigError("--out " + std::string(e.what()));
      }
    }
    tools::check_out_dir(out, fresh || config.launch.fresh || out_held);
    tools::make_out_dir(out);
    if (!out_held) tools::clear_run_results(out);
    bus::DdsOptions options = config.bus;
    options.self_id = bus::kWorldId;
    options.security = config.security;
    if (!security_dir.empty()) options.security.dir = security_dir;
    bus::DdsBus dds(options);
    dds.set_experiment(id);  // another experiment on the domain never matches ours
    // A signal does not stop the bus: it asks the node to end the experiment cleanly (results
    // flushed, robots told to save), and the loop goes on until the node has finished.
    tools::stop_on_signals(nullptr);
    dds.set_faults(config.faults);
    tools::ResultsWriter sink(out, config, text, id);
    world::WorldNode node(dds, config.world, config.run, id, text, &sink);
    std::unique_ptr<tools::Recorder> recorder;
    if (policy->kind != tools::RecordPolicy::Kind::kNone) {
      recorder = std::make_unique<tools::Recorder>((std::filesystem::path(out) / "recording.sqlite").string(), id,
                                                   text, config.world.chasers, *policy);
      node.set_recorder(recorder.get());
    }
    spdlog::info("experiment {} on domain {}: {} chasers, {} rounds", tools::format_experiment_id(id),
                 options.domain, config.world.chasers, config.run.rounds);
    node.start();
    bool stopping = false;
    dds.spin([&] {
      if (tools::stop_signalled() && !stopping) {
        stopping = true;
        spdlog::warn("stop requested by signal: ending the experiment");
        node.request_stop();
      }
      return node.finished();
    });
    if (recorder) recorder->close();  // throws, naming the file, if it cannot be completed
    if (!node.error().empty()) return tools::decided_exit(EXIT_FAILURE);  // the node logged it
    return tools::decided_exit(stopping ? 130 : EXIT_SUCCESS);
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return EXIT_FAILURE;
  }
}
