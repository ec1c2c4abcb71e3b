#include "tools/experiment.hpp"

#include <signal.h>
#include <sys/resource.h>
#include <unistd.h>

#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "agents/chaser_node.hpp"
#include "agents/escapee_node.hpp"
#include "bus/local_bus.hpp"
#include "tools/app.hpp"
#include "tools/launcher.hpp"
#include "tools/local_state_source.hpp"
#include "tools/plots.hpp"
#include "tools/recording.hpp"
#include "tools/results.hpp"
#include "tools/rounds_csv.hpp"
#include "tools/slurm.hpp"
#include "tools/web_view.hpp"
#include "world/rounds.hpp"
#include "world/world_node.hpp"

namespace pursuit::tools {
namespace fs = std::filesystem;
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

void write_file(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  if (!out) throw std::runtime_error(path.string() + ": cannot write");
}

nlohmann::json read_json(const fs::path& path) {
  std::ifstream in(path);
  if (!in) return nlohmann::json();
  try {
    return nlohmann::json::parse(in);
  } catch (const std::exception& e) {
    spdlog::error("{}: not valid JSON: {}", path.string(), e.what());
    return nlohmann::json();
  }
}

// One line of progress on stderr: rounds done, capture rate so far, cycles per second.
class Progress {
 public:
  Progress(bool on, uint32_t total) : on_(on && isatty(STDERR_FILENO)), plain_(on && !on_), total_(total) {}
  // A bar with the training rounds done, the capture rate overall and over the last 100 rounds,
  // cycles/s and the time left; on a terminal one line redrawn in place, else a line every 10 s.
  void show(uint64_t rounds, uint64_t captures, double cycles_per_s, double elapsed) {
    if (!on_ && !plain_) return;
    if (history_.empty() || history_.back().first != rounds) history_.emplace_back(rounds, captures);
    while (history_.size() > 101) history_.pop_front();
    if (on_ && elapsed - last_drawn_ < 0.1 && rounds < total_) return;  // at most 10 redraws a second
    if (plain_ && elapsed - last_drawn_ < 10.0) return;
    last_drawn_ = elapsed;
    const double done = total_ ? std::min(1.0, static_cast<double>(rounds) / total_) : 0.0;
    constexpr int kWidth = 24;
    std::string bar(kWidth, '.');
    for (int i = 0; i < static_cast<int>(done * kWidth + 0.5) && i < kWidth; ++i) bar[static_cast<std::size_t>(i)] = '#';
    const auto& first = history_.front();
    const uint64_t window = rounds - first.first;
    const double trailing = window ? 100.0 * static_cast<double>(captures - first.second) / static_cast<double>(window) : 0.0;
    char eta[32] = "--";
    if (done > 0.0 && done < 1.0) std::snprintf(eta, sizeof eta, "%.0f s", elapsed * (1.0 - done) / done);
    if (done >= 1.0) std::snprintf(eta, sizeof eta, "0 s");
    char buf[240];
    std::snprintf(buf, sizeof buf, "[%s] %3.0f%%  round %llu/%u  capture %.1f%% (last %llu: %.1f%%)  %.0f cycles/s  %.0f s, ETA %s",
                  bar.c_str(), 100.0 * done, static_cast<unsigned long long>(rounds), total_,
                  rounds ? 100.0 * captures / rounds : 0.0, static_cast<unsigned long long>(window), trailing,
                  cycles_per_s, elapsed, eta);
    std::fprintf(stderr, on_ ? "\r%s\x1b[K" : "%s\n", buf);
  }
  void done() {
    if (on_) std::fprintf(stderr, "\n");
  }

 private:
  bool on_;
  bool plain_;
  uint32_t total_;
  double last_drawn_ = -1e9;
  std::deque<std::pair<uint64_t, uint64_t>> history_;  // (rounds, captures) of the last 100 rounds
};

// While alive: the default logger (and every node logger cloned from it) also writes to `path`,
// and its console sinks show warnings and errors only.
class LogToRunFolder {
 public:
  explicit LogToRunFolder(const std::string& path) : logger_(spdlog::default_logger()) {
    for (const spdlog::sink_ptr& s : logger_->sinks()) {
      levels_.emplace_back(s, s->level());
      s->set_level(std::max(s->level(), spdlog::level::warn));
    }
    try {
      file_ = std::make_shared<spdlog::sinks::basic_file_sink_mt>(path, true);
      logger_->sinks().push_back(file_);
    } catch (const spdlog::spdlog_ex& e) {
      spdlog::warn("cannot log to {}: {}", path, e.what());
    }
  }
  ~LogToRunFolder() {
    auto& sinks = logger_->sinks();
    sinks.erase(std::remove(sinks.begin(), sinks.end(), file_), sinks.end());
    for (auto& [s, level] : levels_) s->set_level(level);
  }
  LogToRunFolder(const LogToRunFolder&) = delete;
  LogToRunFolder& operator=(const LogToRunFolder&) = delete;

 private:
  std::shared_ptr<spdlog::logger> logger_;
  std::vector<std::pair<spdlog::sink_ptr, spdlog::level::level_enum>> levels_;
  spdlog::sink_ptr file_;
};

// The --record policy of a run, or a ConfigError naming the flag.
RecordPolicy record_policy(const std::string& text) {
  std::string why;
  const std::optional<RecordPolicy> p = RecordPolicy::parse(text, &why);
  if (!p) throw ConfigError("--record: " + why);
  return *p;
}

// Says on the console when the chasers go on from Q-tables already trained (learning carries over
// between runs unless --fresh): "continuing 30 rounds of training from qtables/; --fresh to start over".
void announce_tables(const ExperimentConfig& config) {
  if (config.launch.fresh || config.launch.qtable_dir.empty()) return;
  const agents::QTableShape shape = agents::ChaserNode::table_shape(config.chaser);
  std::vector<uint32_t> trained;
  for (int i = 1; i <= config.world.chasers; ++i) {
    const std::string path = agents::qtable_path(config.launch.qtable_dir, i);
    std::error_code ec;
    if (!fs::exists(path, ec)) continue;
    agents::QTable table;
    agents::QTableFileInfo info;
    if (agents::load_qtable(path, shape, &table, &info).empty()) trained.push_back(info.rounds_trained);
  }
  if (trained.empty()) return;
  const auto [lo, hi] = std::minmax_element(trained.begin(), trained.end());
  const std::string rounds = *lo == *hi ? std::to_string(*lo) : std::to_string(*lo) + "-" + std::to_string(*hi);
  std::fprintf(stderr, "continuing %s rounds of training of %zu chaser%s from %s; --fresh to start over\n",
               rounds.c_str(), trained.size(), trained.size() == 1 ? "" : "s", config.launch.qtable_dir.c_str());
}

// Every identity a secured run signs in with must have its files (a robot started with a broken
// folder would only fail after the others waited for it). In-process there is no DDS to secure.
void check_security(const ExperimentConfig& config, const RunOptions& options) {
  if (!config.security.enabled()) return;
  if (config.launch.mode == "inprocess") {
    std::fprintf(stderr, "note: --security applies to DDS; an in-process run has none\n");
    return;
  }
  std::vector<int32_t> ids{bus::kWorldId, bus::kEscapeeId};
  for (int i = 1; i <= config.world.chasers; ++i) ids.push_back(i);
  if (options.view) ids.push_back(bus::kFirstToolId);
  for (int32_t id : ids) {
    const std::string bad = bus::check_security_files(config.security.dir, bus::security_identity(id));
    if (!bad.empty()) throw ConfigError(bad);
  }
}

// The --security flag every child of a secured run gets, with an absolute folder (children may
// run elsewhere, and Fast DDS wants file:///abs/path).
std::vector<std::string> security_args(const ExperimentConfig& config) {
  if (!config.security.enabled()) return {};
  return {"--security", fs::absolute(config.security.dir).lexically_normal().string()};
}

void append(std::vector<std::string>* argv, const std::vector<std::string>& more) {
  argv->insert(argv->end(), more.begin(), more.end());
}

// Everything a run can know to be wrong before it starts, checked before any output is opened or
// any robot runs: the config fits one experiment sample, and every chaser's Q-table folder and file
// (throws ConfigError naming the culprit).
void preflight(const ExperimentConfig& config, const RunOptions& options) {
  check_config_size(config, "the effective config");
  check_security(config, options);
  // A page that cannot listen fails the run: say so before the run folder is touched (in-process it
  // failed after rounds.csv existed, which then blocked the retry; distributed ran without a page).
  if (options.view && options.view_port > 0 && !port_free(options.view_port)) {
    throw ConfigError("--view " + std::to_string(options.view_port) + ": cannot listen on 127.0.0.1:" +
                      std::to_string(options.view_port) + " (in use?)");
  }
  record_policy(options.record);
  std::error_code ec;
  if (fs::exists(options.out_dir, ec) && !fs::is_directory(options.out_dir, ec)) {
    throw ConfigError(options.out_dir + ": the run folder (--out) is not a folder");
  }
  if (!fs::exists(options.out_dir, ec)) {
    // It is made later, once every other check passed: the nearest folder above must take it.
    fs::path above = fs::absolute(options.out_dir, ec).parent_path();
    while (above.has_parent_path() && above != above.parent_path() && !fs::exists(above, ec)) above = above.parent_path();
    if (!fs::is_directory(above, ec) || ::access(above.c_str(), W_OK | X_OK) != 0) {
      throw ConfigError("--out " + options.out_dir + ": cannot make the folder: " + above.string() +
                        (fs::is_directory(above, ec) ? " is not writable" : " is not a folder"));
    }
  }
  const agents::QTableStore store(config.launch.qtable_dir, config.launch.fresh);
  const agents::QTableShape shape = agents::ChaserNode::table_shape(config.chaser);
  for (int i = 1; i <= config.world.chasers; ++i) {
    const std::string err = store.check(i, shape);
    if (!err.empty()) throw ConfigError("chaser " + std::to_string(i) + ": " + err);
  }
  // Room for one table each is not room for the team: the chasers save together, at the end.
  if (const std::string err = store.check_room(shape, config.world.chasers); !err.empty()) throw ConfigError(err);
  announce_tables(config);
  // An arena with no room for the robots fails its first round: say so before anything is written.
  if (config.run.rounds > 0) {
    world::WorldState state;
    if (!world::start_round(config.world, state, 1, world::training_start_rng(config.run.seed, 1))) {
      throw ConfigError(no_room_text(config.world));
    }
  }
  // A run that ends before its first checkpoint is never evaluated: say so before it runs.
  const std::vector<uint32_t> checkpoints = config.run.checkpoint_rounds();
  if (config.run.eval_rounds > 0 && !checkpoints.empty() &&
      config.run.rounds < *std::min_element(checkpoints.begin(), checkpoints.end())) {
    std::fprintf(stderr,
                 "warning: %u training rounds end before the first checkpoint (%u, run.checkpoints): no evaluation "
                 "rounds will run\n",
                 config.run.rounds, *std::min_element(checkpoints.begin(), checkpoints.end()));
  }
}

// What a run writes into its folder, besides config.toml and the logs: an earlier run's copies go
// before a new run starts, so that no file of it can pass for this run's (a summary.json of a
// finished run beside the rounds.csv of one killed part-way, say).
constexpr const char* kRunResultFiles[] = {"rounds.csv",        "summary.json",          "processes.json",
                                           "capture_curve.csv", "capture_eval.csv",      "capture_rate.gp",
                                           "capture_rate.png",  "recording.sqlite",      "recording.sqlite-wal",
                                           "recording.sqlite-shm", "recording.sqlite-journal",
                                           // space set aside by the results writer, left by a killed world
                                           "summary.json.tmp", "capture_curve.csv.tmp", "processes.json.tmp"};

// The run folder, held for the run (returned: the caller keeps it until the run is over), cleared
// of an earlier run's results, with this run's config.toml.
[[nodiscard]] FolderHold prepare_out_dir(const ExperimentConfig& config, const RunOptions& options, std::string* text) {
  preflight(config, options);
  make_out_dir(options.out_dir);
  std::optional<FolderHold> hold;
  try {
    hold.emplace(options.out_dir);
  } catch (const std::runtime_error& e) {
    throw ConfigError("--out " + std::string(e.what()));
  }
  clear_run_results(options.out_dir);
  // A fresh start backs up the whole team's tables here, all or none, rather than each robot its
  // own: one table that cannot be moved would otherwise leave new tables beside old ones. The robots
  // then find no table and start new ones (a robot started by hand with --fresh backs up its own).
  if (config.launch.fresh && !config.launch.qtable_dir.empty()) {
    const std::string err = agents::backup_team(config.launch.qtable_dir, config.world.chasers);
    if (!err.empty()) throw ConfigError(err);
  }
  *text = to_toml(config);
  write_file(fs::path(options.out_dir) / "config.toml", *text);
  return std::move(*hold);
}

// The launcher's own facts of a run, beside the world's summary.json (which only the world, or for
// a killed world the rebuild from rounds.csv, writes): each process's peak RSS and exit code, and
// the launcher's wall time.
nlohmann::json processes_json(const RunResult& result) {
  nlohmann::json procs = nlohmann::json::array();
  for (const ProcessStat& p : result.processes) {
    procs.push_back({{"name", p.name}, {"max_rss_mb", p.max_rss_kb / 1024.0}, {"exit_code", p.exit_code}});
  }
  return {{"processes", procs}, {"wall_seconds", result.wall_seconds}};
}

RunResult finish(const RunOptions& options, RunResult result) {
  write_json_atomically(fs::path(options.out_dir) / "processes.json", processes_json(result));
  result.summary = read_json(fs::path(options.out_dir) / "summary.json");
  if (!result.summary.is_object() && result.exit_code == 0) {
    spdlog::error("{}: no summary.json was written", options.out_dir);
    result.exit_code = EXIT_FAILURE;
  }
  if (options.plot && result.summary.is_object()) plot_capture_rate(options.out_dir);
  if (options.print_summary && result.summary.is_object()) {
    std::fputs(format_summary(result.summary).c_str(), stdout);
    std::printf("results: %s\n", options.out_dir.c_str());
  }
  return result;
}

// Prints the web view's URL once its log has it ("pursuit view: http://..."); true when printed
// or when the view reported that it cannot serve.
bool announce_view(const fs::path& log) {
  std::ifstream in(log);
  std::string line;
  while (std::getline(in, line)) {
    const auto at = line.find("pursuit view: http");
    if (at != std::string::npos) {
      // On a terminal the progress line is being redrawn: clear it first.
      std::fprintf(stderr, "%s%s\n", isatty(STDERR_FILENO) ? "\r\x1b[K" : "", line.substr(at).c_str());
      return true;
    }
    if (line.find("[error]") != std::string::npos) {
      std::fprintf(stderr, "web view: %s\n", line.c_str());
      return true;
    }
  }
  return false;
}

// A world that was killed wrote no summary.json: rebuild what its rounds.csv holds, marked stopped
// and not reproducible, its error saying `why` and who rebuilt it. Nothing if the world wrote one.
void rebuild_missing_summary(const fs::path& out, const ExperimentConfig& config, const std::string& text, uint64_t id,
                             const std::string& why, const std::string& by, double wall_seconds) {
  if (fs::exists(out / "summary.json")) return;
  std::ifstream in(out / "rounds.csv", std::ios::binary);
  std::stringstream csv;
  csv << in.rdbuf();
  world::WorldSummary s;
  std::string rebuilt;
  uint64_t rows = 0;
  try {
    s = summary_from_rounds(csv.str(), (out / "rounds.csv").string(), id);
    rebuilt = "(" + std::to_string(s.training_rounds) + " training rounds; no checkpoints)";
    rows = s.training_rounds + s.eval_rounds + s.degraded_rounds;
  } catch (const RoundsCsvError& e) {
    s = world::WorldSummary{};
    s.experiment_id = id;
    rebuilt = "(which could not be read: " + std::string(e.what()) + ")";
  }
  s.stopped = true;
  s.deterministic = false;
  s.error = why + ": summary.json rebuilt by " + by + " from rounds.csv " + rebuilt;
  try {
    write_json_atomically(out / "summary.json", summary_json(s, config, text, wall_seconds, 0.0, rows));
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
  }
}

// What killed or crashed processes left in /dev/shm, said once as a run starts (this run cleans up
// after its own processes; nothing cleans up after a robot started by hand and killed).
void say_stale_shm_files() {
  const std::string hint = stale_shm_hint(look_at_shm());
  if (!hint.empty()) spdlog::info("{}", hint);
}

// How long robots may take to end once the world has: they notice it within their lease, save and
// say bye in well under a second; past this bound they are stopped (SIGTERM: they save as they go).
constexpr auto kRobotsAfterWorld = std::chrono::seconds(15);

// The world task of a `pursuit slurm-run` step, watched from the batch node, where Slurm's block
// distribution puts task 0. In discovery-server mode a robot learns that a peer ended only from
// the server, and a robot the server dropped for a while (held up past its lease) never learns of
// an end in that while (docs/failures.md): without this watch it would keep the step, and the
// job, alive to the job's time limit.
class WorldTaskWatch {
 public:
  WorldTaskWatch(std::string program, std::string out) : program_(std::move(program)), out_(std::move(out)) {}

  // Looks for the world process (at most once a second, until found), or notes when it is gone.
  void update(Clock::time_point now) {
    if (gone_) return;
    if (pid_ < 0) {
      if (now < next_look_) return;
      next_look_ = now + std::chrono::seconds(1);
      pid_ = find_process(program_, "--out", out_);
      if (pid_ < 0) return;
      const std::string job = environment_value(pid_, "SLURM_JOB_ID"), step = environment_value(pid_, "SLURM_STEP_ID");
      if (!job.empty() && !step.empty()) step_ = job + "." + step;
      spdlog::debug("the world task runs here as process {}, in step {}", pid_, step_.empty() ? "?" : step_);
      return;
    }
    if (!is_process(pid_, program_, "--out", out_)) gone_ = now;
  }
  // How long ago the world was seen gone; nothing while it runs or was never seen.
  std::optional<Clock::duration> gone_for(Clock::time_point now) const {
    if (!gone_) return std::nullopt;
    return now - *gone_;
  }
  // The world's job step, JOB.STEP, as its environment said; "" if it could not be read.
  const std::string& step() const { return step_; }

 private:
  static std::string environment_value(pid_t pid, const std::string& name) {
    std::ifstream in("/proc/" + std::to_string(pid) + "/environ", std::ios::binary);
    std::string entry;
    while (std::getline(in, entry, '\0')) {
      if (entry.compare(0, name.size() + 1, name + "=") == 0) return entry.substr(name.size() + 1);
    }
    return "";
  }

  std::string program_;
  std::string out_;
  std::string step_;
  pid_t pid_ = -1;
  Clock::time_point next_look_{};
  std::optional<Clock::time_point> gone_;
};

}  // namespace

RunResult run_inprocess(const ExperimentConfig& config_in, const RunOptions& options) {
  ExperimentConfig config = config_in;
  config.launch.mode = "inprocess";
  if (config.run.start_paused && !options.view) {
    // Nothing else could send the run command: it would wait for ever.
    throw ConfigError(
        "run.start_paused = true: an in-process run takes controls only from its web page; add --view (Run on the "
        "page starts it), or run --mode distributed and start it with pursuit ctl run");
  }
  std::string text;
  const FolderHold hold = prepare_out_dir(config, options, &text);
  const uint64_t id = experiment_id(text);
  const auto start = Clock::now();

  bus::LocalNetwork net;
  bus::LocalBus& world_bus = net.attach(bus::kWorldId);
  bus::LocalBus& escapee_bus = net.attach(bus::kEscapeeId);
  std::vector<bus::LocalBus*> chaser_bus;
  for (int i = 1; i <= config.world.chasers; ++i) chaser_bus.push_back(&net.attach(i));
  for (bus::LocalBus* b : chaser_bus) b->set_faults(config.faults);
  world_bus.set_faults(config.faults);
  escapee_bus.set_faults(config.faults);

  // The nodes' logs go to the run folder's inprocess.log; the console keeps warnings and errors,
  // so the progress bar is never spliced with log lines.
  const LogToRunFolder logs((fs::path(options.out_dir) / "inprocess.log").string());
  Progress progress(options.progress, config.run.rounds);
  ResultsWriter sink(options.out_dir, config, text, id);
  uint64_t cycles_seen = 0;
  sink.on_progress([&](uint64_t rounds, uint64_t captures, uint64_t cycles) {
    cycles_seen = cycles;
    const double t = seconds_since(start);
    progress.show(rounds, captures, t > 0 ? static_cast<double>(cycles) / t : 0.0, t);
  });
  world::WorldNode world(world_bus, config.world, config.run, id, text, &sink);
  std::unique_ptr<Recorder> recorder;
  const RecordPolicy policy = record_policy(options.record);
  if (policy.kind != RecordPolicy::Kind::kNone) {
    recorder = std::make_unique<Recorder>((fs::path(options.out_dir) / "recording.sqlite").string(), id, text,
                                          config.world.chasers, policy);
    world.set_recorder(recorder.get());
  }
  agents::EscapeeNode escapee(escapee_bus, config.escapee, id, config.run.seed);
  std::vector<std::unique_ptr<agents::ChaserNode>> chasers;
  for (int i = 1; i <= config.world.chasers; ++i) {
    chasers.push_back(std::make_unique<agents::ChaserNode>(
        *chaser_bus[static_cast<std::size_t>(i - 1)], i, config.chaser, config.world.chasers, id,
        config.run.seed, agents::QTableStore(config.launch.qtable_dir, config.launch.fresh)));
  }
  for (auto& c : chasers) c->set_faults(config.faults);

  // The web view: a tool participant on the same network, served on the HTTP server's threads.
  // Watching never changes results: it only reads samples, and its controls are the user's.
  std::unique_ptr<LocalStateSource> view_source;
  std::unique_ptr<WebView> web;
  if (options.view) {
    std::string why;
    const std::optional<ViewScene> scene = scene_from_config(id, text, &why);
    if (!scene) throw ConfigError("--view: " + why);
    view_source = std::make_unique<LocalStateSource>(net, bus::kFirstToolId, *scene);
    web = std::make_unique<WebView>(*view_source);
    try {
      web->start(options.view_port, "--view");
    } catch (const std::runtime_error& e) {
      throw ConfigError(e.what());
    }
    // Paced cycles (run.sleep_ms) and pauses then take real time, so a person can watch.
    net.set_real_time(true);
    std::printf("pursuit view: %s  (in-process run; Stop on the page or Ctrl-C ends it)\n", web->url().c_str());
    std::fflush(stdout);
    if (options.open_view) open_in_browser(web->url());
  }
  stop_on_signals(nullptr);
  for (auto& c : chasers) c->start();
  escapee.start();
  world.start();
  if (view_source) view_source->start();
  bool stopping = false;
  auto all_done = [&] {
    if (view_source) view_source->publish_queued();
    if (stop_signalled()) {
      if (!world.finished() && !stopping) {
        stopping = true;
        world.request_stop();
      } else if (world.finished()) {
        // The world is over (the robots said bye, or it gave up on them): a stop signal ends the
        // run even if a robot never finishes.
        return true;
      }
    }
    if (!world.finished()) return false;
    for (auto& c : chasers) {
      if (!c->finished()) return false;
    }
    return escapee.finished();
  };
  // A world that failed at start (its checks) runs no round: nothing would ever finish the robots.
  const bool completed = (world.finished() && !world.error().empty()) || net.run(all_done);
  progress.done();

  RunResult result;
  result.wall_seconds = seconds_since(start);
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  result.processes.push_back(ProcessStat{"inprocess", usage.ru_maxrss, 0});
  std::string error = world.error();
  if (recorder) {
    try {
      recorder->close();
    } catch (const std::exception& e) {
      if (error.empty()) error = e.what();
    }
  }
  for (auto& c : chasers) {
    if (error.empty()) error = c->error();
  }
  if (error.empty()) error = escapee.error();
  if (!completed && error.empty()) error = "the in-process experiment stalled: nothing left to deliver";
  if (!error.empty()) {
    spdlog::error("{}", error);
    result.exit_code = EXIT_FAILURE;
  } else if (stopping) {
    // Stopped by a signal before its end, as a distributed run's world says with 130: results
    // kept, but not the run asked for (a sweep reruns it on --resume).
    result.exit_code = 130;
  }
  // The results first, then the page: a slow or idle browser connection held the run's end (the
  // recording unfolded, processes.json unwritten) for as long as it stayed.
  result = finish(options, result);
  if (web) web->stop();
  return result;
}

RunResult run_distributed(const ExperimentConfig& config_in, const RunOptions& options) {
  ExperimentConfig config = config_in;
  config.launch.mode = "distributed";
  std::string text;
  const FolderHold hold = prepare_out_dir(config, options, &text);
  const uint64_t id = experiment_id(text);
  const fs::path out(options.out_dir);
  const std::string cfg = (out / "config.toml").string();
  const std::string exe = executable_dir();
  const auto start = Clock::now();

  stop_on_signals(nullptr);
  RunResult result;
  {
    ProcessGroup group;
    say_stale_shm_files();
    const auto spawn = [&](const std::string& name, const std::vector<std::string>& argv, const std::string& log) {
      return group.spawn(name, options.wrap ? options.wrap(name, argv) : argv, log);
    };
    const std::vector<std::string> secured = security_args(config);
    std::vector<std::string> world_argv{exe + "/pursuit-world", "--config", cfg, "--out", options.out_dir, "--out-held",
                                        "--record", record_policy(options.record).text()};
    append(&world_argv, secured);
    const std::size_t world = spawn("world", world_argv, (out / "world.log").string());
    // The robots, restarted when they crash (run.restarts times each).
    struct Robot {
      std::string name;
      std::vector<std::string> argv;
      std::size_t index = 0;
      uint32_t restarts = 0;
      std::optional<Clock::time_point> crashed_at;
      bool udp_only = false;  // restarted after a signal with bus.transport=udp (below)
    };
    // A restart waits until the peers dropped the dead participant (its lease, twice): a new one
    // that came up beside it, on the same participant id and ports, was seen never to join.
    const auto restart_delay = std::chrono::milliseconds(
        config.bus.liveliness_ms == 0 ? 10000 : 2 * static_cast<int64_t>(config.bus.liveliness_ms));
    std::vector<Robot> robots;
    std::vector<std::string> escapee_argv{exe + "/pursuit-escapee", "--config", cfg, "--experiment",
                                          format_experiment_id(id)};
    append(&escapee_argv, secured);
    robots.push_back({"escapee", escapee_argv, 0, 0, std::nullopt});
    for (int i = 1; i <= config.world.chasers; ++i) {
      std::vector<std::string> argv{exe + "/pursuit-chaser", "--id", std::to_string(i), "--config", cfg,
                                    "--experiment", format_experiment_id(id), "--qtable-dir",
                                    config.launch.qtable_dir};
      if (config.launch.fresh) argv.push_back("--fresh");
      append(&argv, secured);
      robots.push_back({"chaser." + std::to_string(i), argv, 0, 0, std::nullopt});
    }
    for (Robot& r : robots) r.index = spawn(r.name, r.argv, (out / (r.name + ".log")).string());
    std::set<std::size_t> replaced;  // children a restart took over from
    const auto restart_crashed = [&] {
      for (Robot& r : robots) {
        const Child& c = group.child(r.index);
        if (c.running || c.exit_code == 0 || c.exit_code == 130) continue;
        if (r.restarts >= config.launch.restarts) continue;
        if (!r.crashed_at) r.crashed_at = Clock::now();
        if (Clock::now() - *r.crashed_at < restart_delay) continue;
        r.crashed_at.reset();
        r.restarts++;
        // It rejoins with its last saved table: never --fresh again, that would discard it.
        r.argv.erase(std::remove(r.argv.begin(), r.argv.end(), std::string("--fresh")), r.argv.end());
        // Its successor would listen on the same Fast DDS shared-memory port again (the first
        // free one), which its peers still have open as the old one: after a kill such a successor
        // was seen to hear nobody and never join (2 restarts in 50 on 2026-12-18), and after an
        // exit of its own too (an escapee that took a stalled world for lost, in CI on
        // 2026-12-21; docs/failures.md). So it comes back on UDP only; its peers reach it there as
        // they would on another machine.
        if (config.bus.transport == "default" && !r.udp_only) {
          r.argv.insert(r.argv.end(), {"--set", "bus.transport=udp"});
          r.udp_only = true;
        }
        spdlog::warn("{} exited with {}{}: restarting it ({} of run.restarts = {}{})", r.name, c.exit_code,
                     c.exit_code > 128 ? " (signal " + std::to_string(c.exit_code - 128) + ")" : std::string(),
                     r.restarts, config.launch.restarts, r.udp_only ? "; over UDP only" : "");
        replaced.insert(r.index);
        r.index = spawn(r.name, r.argv, (out / (r.name + ".log")).string());
      }
    };

    // The domain is random: say it, and how to watch the run, before anything else.
    const std::string view_line = exe + "/pursuit view --domain " + std::to_string(config.bus.domain);
    std::fprintf(stderr, "domain %d, experiment %s; watch it with:\n  %s\n", config.bus.domain,
                 format_experiment_id(id).c_str(), view_line.c_str());
    if (config.run.start_paused) {
      std::string run_line = exe + "/pursuit ctl run --domain " + std::to_string(config.bus.domain);
      for (const std::string& a : secured) run_line += " " + a;
      std::fprintf(stderr, "run.start_paused: it holds before the first round; start it with:\n  %s\n",
                   run_line.c_str());
    }
    const fs::path view_log = out / "view.log";
    bool view_announced = !options.view;
    if (options.view) {
      std::vector<std::string> view_argv{exe + "/pursuit", "view", "--domain", std::to_string(config.bus.domain),
                                         "--experiment", format_experiment_id(id), "--port",
                                         std::to_string(options.view_port), "--until-end"};
      if (options.open_view) view_argv.push_back("--open");
      append(&view_argv, secured);
      spawn("view", view_argv, view_log.string());
    }

    Progress progress(options.progress, config.run.rounds);
    RoundsTail tail(out / "rounds.csv");
    bool signalled = false;
    while (group.poll()) {
      if (!view_announced) view_announced = announce_view(view_log);
      if (!group.child(world).running) break;
      if (!signalled && !stop_signalled()) restart_crashed();
      if (stop_signalled() && !signalled) {
        // Only the world is told: it ends the experiment, and the robots save and say bye.
        signalled = true;
        spdlog::warn("stopping: the world flushes its results, the chasers save their Q-tables");
        kill(group.child(world).pid, SIGTERM);
      }
      tail.update();
      const double t = seconds_since(start);
      progress.show(tail.train(), tail.captures(), t > 0 ? static_cast<double>(tail.cycles()) / t : 0.0, t);
      std::this_thread::sleep_for(std::chrono::milliseconds(200));  // progress refresh period
    }
    progress.done();
    // The world is done (or failed): robots say bye and exit on their own; give them a bound.
    if (!group.wait_all(kRobotsAfterWorld)) {
      // As long again to save: a robot whose dead peers' shared memory costs it 1 s per lock took
      // 3 s to get to its save (docs/failures.md), as long as stop_all's own grace.
      spdlog::warn("some robot processes did not exit; stopping them");
      group.stop_all(kRobotsAfterWorld);
    }
    const int removed = group.clean_shm(config.bus.domain);
    if (removed) spdlog::debug("removed {} Fast DDS files from /dev/shm", removed);
    const Child& w = group.child(world);
    if (w.exit_code != 0) {
      rebuild_missing_summary(out, config, text, id,
                              "the world exited with " + std::to_string(w.exit_code) +
                                  (w.exit_code > 128 ? " (signal " + std::to_string(w.exit_code - 128) + ")" : std::string()),
                              "pursuit run", seconds_since(start));
    }
    for (std::size_t k = 0; k < group.children().size(); ++k) {
      const Child& c = group.children()[k];
      if (replaced.count(k)) {
        // Crashed and restarted: the run went on (the world's summary lists the loss).
        result.processes.push_back(ProcessStat{c.name + " (crashed, restarted)", c.max_rss_kb, c.exit_code});
        continue;
      }
      result.processes.push_back(ProcessStat{c.name, c.max_rss_kb, c.exit_code});
      if (c.name == "view") {
        // Watching is not the experiment: a view that failed does not fail the run.
        if (c.exit_code != 0) spdlog::warn("the web view exited with {}: see {}", c.exit_code, view_log.string());
        continue;
      }
      if (c.exit_code != 0 && result.exit_code == 0) {
        spdlog::error("{} exited with {}: see {}", c.name, c.exit_code, (out / (c.name + ".log")).string());
        result.exit_code = c.exit_code == 130 ? 130 : EXIT_FAILURE;
      }
    }
  }
  result.wall_seconds = seconds_since(start);
  return finish(options, result);
}

RunResult run_slurm_job(const ExperimentConfig& config_in, const RunOptions& options, const SlurmJobOptions& job) {
  ExperimentConfig config = config_in;
  config.launch.mode = "distributed";
  const std::string server_tool = find_on_path("fast-discovery-server");
  if (server_tool.empty()) {
    throw ConfigError("fast-discovery-server: not found on PATH (Debian package fastdds-tools; the program "
                      "`fastdds discovery` runs)");
  }
  const std::string srun = find_on_path("srun");
  if (srun.empty()) throw ConfigError("srun: not found on PATH (pursuit slurm-run runs inside a Slurm job)");
  const auto colon = job.server.rfind(':');
  if (colon == std::string::npos) throw ConfigError("discovery server " + job.server + ": expected IP:PORT");
  std::string text;
  const FolderHold hold = prepare_out_dir(config, options, &text);
  const uint64_t id = experiment_id(text);
  const fs::path out(options.out_dir);
  const std::string cfg = fs::absolute(out / "config.toml").string();
  const std::string out_abs = fs::absolute(out).string();
  const std::string exe = executable_dir();
  const std::string qtables = fs::absolute(config.launch.qtable_dir).string();
  const auto start = Clock::now();

  // World on task 0, which Slurm's block distribution places on the first node (this one, where
  // the server runs); the robots wherever Slurm puts the other tasks.
  std::vector<SlurmTask> tasks;
  tasks.push_back({0, {exe + "/pursuit-world", "--config", cfg, "--out", out_abs, "--out-held", "--log", out_abs + "/world.log",
                       "--record", record_policy(options.record).text()}});
  tasks.push_back({1, {exe + "/pursuit-escapee", "--config", cfg, "--experiment", format_experiment_id(id), "--log",
                       out_abs + "/escapee.log"}});
  for (int i = 1; i <= config.world.chasers; ++i) {
    std::vector<std::string> argv{exe + "/pursuit-chaser", "--id", std::to_string(i), "--config", cfg,
                                  "--experiment", format_experiment_id(id), "--qtable-dir", qtables, "--log",
                                  out_abs + "/chaser." + std::to_string(i) + ".log"};
    if (config.launch.fresh) argv.push_back("--fresh");
    tasks.push_back({i + 1, argv});
  }
  for (SlurmTask& task : tasks) append(&task.argv, security_args(config));
  if (job.tasks < static_cast<int>(tasks.size())) {
    throw ConfigError("the Slurm job has " + std::to_string(job.tasks) + " tasks; this experiment needs " +
                      std::to_string(tasks.size()) + " (world, escapee, " + std::to_string(config.world.chasers) +
                      " chasers): sbatch --ntasks=" + std::to_string(tasks.size()));
  }
  const fs::path prog = out / "tasks.conf";
  write_file(prog, multi_prog_file(tasks));

  stop_on_signals(nullptr);
  RunResult result;
  {
    ProcessGroup group;
    say_stale_shm_files();
    const std::size_t server = group.spawn(
        "discovery",
        {server_tool, "-i", "0", "-l", job.server.substr(0, colon), "-p", job.server.substr(colon + 1)},
        (out / "discovery.log").string());
    const std::size_t step = group.spawn(
        "srun",
        {srun, "--ntasks=" + std::to_string(tasks.size()), "--kill-on-bad-exit=0",
         "--output=" + out_abs + "/task-%t.out", "--multi-prog", fs::absolute(prog).string()},
        (out / "srun.log").string());
    std::fprintf(stderr, "slurm job %s: discovery server %s, domain %d, experiment %s, %zu tasks\n",
                 std::getenv("SLURM_JOB_ID") ? std::getenv("SLURM_JOB_ID") : "?", job.server.c_str(),
                 config.bus.domain, format_experiment_id(id).c_str(), tasks.size());
    Progress progress(options.progress, config.run.rounds);
    RoundsTail tail(out / "rounds.csv");
    bool signalled = false;
    std::set<long> server_ports;  // the server's own shared-memory ports, looked up while it lives
    const auto note_server_ports = [&] {
      if (!group.child(server).running) return;
      const std::set<long> now = ports_owned_by(group.child(server).pid);
      server_ports.insert(now.begin(), now.end());
    };
    WorldTaskWatch world_task(exe + "/pursuit-world", out_abs);
    // SIGTERM to the step's tasks, through Slurm: each ends as under `pursuit run` (the world
    // flushes its results, the robots save). srun itself, sent SIGTERM, does not pass it on: it
    // kills the tasks ("forcing job termination"), so no table is saved and the world writes no
    // summary (SlurmTest.SlurmRunStoppedAloneStopsItsTasksInOrder). That is only the fallback.
    const std::string scancel = find_program("scancel");
    const auto terminate_step = [&] {
      const bool told = !scancel.empty() && !world_task.step().empty() &&
                        run_program({scancel, "--signal=TERM", world_task.step()}, (out / "srun.log").string(),
                                    std::chrono::seconds(10)) == 0;
      if (told) return;
      spdlog::warn("could not signal the step's tasks through scancel ({}): stopping srun, which kills them "
                   "unsaved", scancel.empty() ? "not on PATH" : world_task.step().empty() ? "the step is not known"
                                                                                        : "it failed, see srun.log");
      kill(group.child(step).pid, SIGTERM);
    };
    enum class Stop { kNone, kTerm, kKill } robots_stopped = Stop::kNone;
    Clock::time_point robots_stopped_at;
    while (group.poll() && group.child(step).running) {
      note_server_ports();
      const auto now = Clock::now();
      world_task.update(now);
      const auto gone = world_task.gone_for(now);
      if (robots_stopped == Stop::kNone && gone && *gone >= kRobotsAfterWorld) {
        spdlog::warn("the world task ended {} s ago and robot tasks still run (a robot that did not see it end, "
                     "see docs/failures.md): stopping them; they save their Q-tables",
                     std::chrono::duration_cast<std::chrono::seconds>(*gone).count());
        terminate_step();
        robots_stopped = Stop::kTerm;
        robots_stopped_at = now;
      } else if (robots_stopped == Stop::kTerm && now - robots_stopped_at >= kRobotsAfterWorld) {
        spdlog::error("robot tasks still run {} s after SIGTERM: killing the step",
                      std::chrono::duration_cast<std::chrono::seconds>(now - robots_stopped_at).count());
        kill(group.child(step).pid, SIGKILL);
        robots_stopped = Stop::kKill;
      }
      if (stop_signalled() && !signalled) {
        signalled = true;
        spdlog::warn("stopping: the world flushes its results, the chasers save their Q-tables");
        terminate_step();
      }
      tail.update();
      const double t = seconds_since(start);
      progress.show(tail.train(), tail.captures(), t > 0 ? static_cast<double>(tail.cycles()) / t : 0.0, t);
      std::this_thread::sleep_for(std::chrono::milliseconds(200));  // progress refresh period
    }
    progress.done();
    const bool server_died = !group.child(server).running;
    note_server_ports();
    group.stop_all();  // the discovery server, once every task is over
    group.clean_shm(config.bus.domain);
    // A task killed in the step (the world, whose writers use data-sharing on its node, this one)
    // leaves its pools: not the group's children's, so clean_shm cannot tell them by pid.
    remove_orphan_pools(group.shm_before());
    // The server's participant is on domain 0 whatever the run's, and a server stopped by a signal
    // leaves its shared-memory port files there. (A UDP-only server, tried instead, once lost a
    // chaser's discovery under load: "Writer ... has no associated participant. Skipping".) Only
    // its own ports: every job's server on this node is on domain 0, and another's port mutex,
    // held by nobody between port openings, must not be taken while that server starts.
    remove_unused_ports(server_ports);
    const Child& s = group.child(step);
    result.processes.push_back(ProcessStat{"srun", s.max_rss_kb, s.exit_code});
    if (server_died) {
      spdlog::error("the discovery server exited early (code {}): see {}", group.child(server).exit_code,
                    (out / "discovery.log").string());
    }
    if (s.exit_code != 0) {
      spdlog::error("srun exited with {}: see {} and the task logs in {}", s.exit_code, (out / "srun.log").string(),
                    out.string());
      // srun does not say which task failed; if it was the world, it wrote no summary.
      rebuild_missing_summary(out, config, text, id, "the Slurm step exited with " + std::to_string(s.exit_code),
                              "pursuit slurm-run", seconds_since(start));
      result.exit_code = s.exit_code == 130 ? 130 : EXIT_FAILURE;
    } else if (server_died) {
      result.exit_code = EXIT_FAILURE;
    }
  }
  result.wall_seconds = seconds_since(start);
  return finish(options, result);
}

void make_out_dir(const std::string& out) {
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) throw ConfigError("--out " + out + ": cannot make the folder: " + ec.message());
}

void check_out_dir(const std::string& out, bool fresh) {
  std::error_code ec;
  if (!fresh && fs::exists(fs::path(out) / "rounds.csv", ec)) {
    throw ConfigError("--out " + out +
                      ": already holds rounds.csv of a run; pass --fresh to replace it, or pick another folder");
  }
}

void clear_run_results(const std::string& dir) {
  for (const char* name : kRunResultFiles) {
    std::error_code ec;
    fs::remove(fs::path(dir) / name, ec);
    if (ec) throw ConfigError((fs::path(dir) / name).string() + ": cannot remove the earlier run's file: " + ec.message());
  }
}

RunResult run_experiment(const ExperimentConfig& config, const RunOptions& options) {
  return config.launch.mode == "inprocess" ? run_inprocess(config, options) : run_distributed(config, options);
}

}  // namespace pursuit::tools
