#pragma once
// Running one experiment, in one process over LocalBus or as separate processes over DDS, and the
// files it leaves: rounds.csv, summary.json, processes.json, config.toml, capture_rate.png, one log
// per process.

#include <nlohmann/json.hpp>

#include <functional>
#include <string>
#include <vector>

#include "tools/config.hpp"

namespace pursuit::tools {

/// How to run, beyond the config.
struct RunOptions {
  std::string out_dir;      // the run folder (created)
  bool progress = true;     // a progress line on stderr while it runs
  bool plot = true;         // make capture_rate.png with gnuplot
  bool print_summary = true;
  bool view = false;   // also serve the web page of this run: distributed, a `pursuit view` on the
                       // run's domain; in-process, a server in this process (and real-time pacing)
  int view_port = -1;  // its port: -1 8080 if free, else any; 0 any free port
  bool open_view = false;  // with view: open the page in the desktop's browser (xdg-open)
  std::string record = "eval";  // which rounds go into recording.sqlite (RecordPolicy::parse)
  /// Distributed: how each process is started, given its name (world, escapee, chaser.K, view)
  /// and its command; empty: as it is. The bench and the loss tests put each robot on a host of
  /// its own with it (NetHosts::wrap).
  std::function<std::vector<std::string>(const std::string& process, const std::vector<std::string>& argv)> wrap;
};

/// One process of a run, for the benchmark.
struct ProcessStat {
  std::string name;  // world, chaser.1, escapee, or inprocess
  long max_rss_kb = 0;
  int exit_code = 0;
};

/// What a run produced. The processes and the launcher's wall time are also in the run folder's
/// processes.json; summary.json is the world's alone.
struct RunResult {
  int exit_code = 0;
  nlohmann::json summary;  // the contents of summary.json
  std::vector<ProcessStat> processes;
  double wall_seconds = 0.0;  // the launcher's, start to end (summary.json has the world's)
};

/// All nodes in this process over LocalBus (the fast training mode).
RunResult run_inprocess(const ExperimentConfig& config, const RunOptions& options);
/// pursuit-world, pursuit-chaser xn and pursuit-escapee as child processes on config.bus.domain.
RunResult run_distributed(const ExperimentConfig& config, const RunOptions& options);
/// Where and how a Slurm job runs its experiment (pursuit slurm-run inside an allocation).
struct SlurmJobOptions {
  std::string server;  // IP:PORT of the discovery server this process starts on this (the first) node
  int tasks = 0;       // tasks of the step: world, escapee, then the chasers
};
/// One distributed experiment as one Slurm job step: a Fast DDS discovery server
/// (fast-discovery-server, what `fastdds discovery` runs) on this node, then `srun --multi-prog`
/// with the world as task 0 (this node), the escapee as task 1 and chaser i as task i + 1, all
/// discovering through the server. config.bus must already say discovery = server at job.server.
RunResult run_slurm_job(const ExperimentConfig& config, const RunOptions& options, const SlurmJobOptions& job);
/// Either, as config.launch.mode says.
RunResult run_experiment(const ExperimentConfig& config, const RunOptions& options);

/// A run folder that already holds results (rounds.csv) is not truncated unless `fresh` says to
/// start anew: throws ConfigError naming the folder.
void check_out_dir(const std::string& out, bool fresh);
/// Makes the run folder `out` (and any above it); throws ConfigError naming --out if it cannot.
void make_out_dir(const std::string& out);
/// Removes every result file an earlier run left in `dir` (rounds.csv, summary.json, the recording,
/// the plots; not config.toml, the logs or the user's own files), so that none can pass for the
/// next run's; throws ConfigError naming a file that cannot be removed.
void clear_run_results(const std::string& dir);

/// The world side of a run: writes rounds.csv as rounds finish and summary.json at the end.
/// Used by pursuit-world and by the in-process runner.
class ResultsWriter;

}  // namespace pursuit::tools
