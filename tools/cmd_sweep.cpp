// pursuit sweep: run a grid of experiment conditions over seeds as child `pursuit run` processes,
// J at a time (local backend) or as a Slurm array job (slurm backend), then aggregate their folders
// across seeds (runs.csv, aggregate.csv, curves.csv and the plots). Both backends run the lines of
// the folder's commands.txt; a backend only decides where each runs. The file format and the
// statistics live in tools/sweep.*, the Slurm scripts in tools/slurm.*.

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "tools/commands.hpp"
#include "tools/config.hpp"
#include "tools/launcher.hpp"
#include "tools/plots.hpp"
#include "tools/rounds_csv.hpp"
#include "tools/slurm.hpp"
#include "tools/sweep.hpp"

namespace pursuit::tools {
namespace {
namespace fs = std::filesystem;

constexpr const char* kSweepFormat = R"(
Sweep file (TOML):
  [sweep]
  name = "table2"              # names the default output folder runs/sweep-<name>-<time>
  config = "base.toml"         # base experiment file, relative to the sweep file, or profile:NAME
                               # (default: profile:paper, what pursuit run runs)
  mode = "inprocess"           # or "distributed" (each run on its own leased DDS domain)
  seeds = [1, 2, 3, 4, 5]      # every condition runs once per seed
  set = ["run.eval_rounds=100"]  # KEY=VALUE overrides common to every run, applied first
  rounds = 10000               # optional: pursuit run --rounds
  eval_rounds = 100            # optional: pursuit run --eval-rounds
then either conditions, each with its own overrides:
  [[condition]]
  name = "advanced"            # also its folder: letters, digits and . _ - = +
  set = ["chaser.advanced=true"]
or a grid whose product makes the conditions (keys in alphabetical order, the first varies slowest;
the condition "advanced=true+use_formation=false" is named from the keys' last parts):
  [grid]
  "chaser.advanced" = [true, false]
  "chaser.use_formation" = [true, false]
Neither: one condition, "default".

Each run is `pursuit run --mode M --config BASE --set ... --seed S --out OUT/<condition>/seed-<S>
--qtable-dir OUT/<condition>/seed-<S>/qtables --fresh --no-progress --no-plot`, its log in
OUT/logs/. At the end: OUT/runs.csv (per run and checkpoint), OUT/aggregate.csv (per condition and
checkpoint: mean eval and train rates across seeds, 95% t-intervals, pooled Wilson interval),
OUT/curves.csv (trailing-100-round training capture rate across seeds), OUT/capture_rate.png and
OUT/checkpoints.png. A failed run is reported with its log and the sweep goes on; the exit code is
then 1. --resume --out OUT keeps the runs that finished and runs the others again; a run stopped
part-way (its summary.json marked stopped) is not finished.

--backend slurm writes the same folder plus OUT/slurm/sweep.sbatch (an array job, task i runs line
i of OUT/commands.txt; --throttle N runs at most N at once, --time is per task, requeued on node
failure) and OUT/slurm/collect.sbatch, submits both (the second with --dependency=afterany on the
first) and returns. --dry-run prints both scripts; --resume --out OUT resubmits only the runs
without results. At any time: pursuit sweep --status OUT (progress), --collect OUT (results from
what finished, failed and missing runs named with their logs).)";

std::atomic<bool> g_stop{false};

void on_signal(int) { g_stop.store(true); }

void install_signals() {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  stop_on_hangup(sa);
}

std::string now_stamp() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  localtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y%m%d-%H%M%S", &tm);
  return buf;
}

std::string duration_text(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  const long s = std::lround(seconds);
  char buf[32];
  if (s >= 3600) std::snprintf(buf, sizeof buf, "%ldh%02ldm", s / 3600, (s / 60) % 60);
  else if (s >= 60) std::snprintf(buf, sizeof buf, "%ldm%02lds", s / 60, s % 60);
  else std::snprintf(buf, sizeof buf, "%lds", s);
  return buf;
}

std::string percent(double x) {
  if (std::isnan(x)) return "  -  ";
  char buf[16];
  std::snprintf(buf, sizeof buf, "%5.1f", 100.0 * x);
  return buf;
}

std::string interval_text(const Interval& i) {
  if (std::isnan(i.mean)) return "-";
  std::string s = percent(i.mean) + "%";
  if (!std::isnan(i.lo)) s += " [" + percent(i.lo) + ", " + percent(i.hi) + "]";
  return s;
}

struct SweepOptions {
  std::string file;
  std::string out;
  unsigned jobs = 0;
  bool dry_run = false;
  bool resume = false;
  std::string backend = "local";
  SlurmOptions slurm;
  std::vector<CLI::Option*> slurm_flags;  // given only with --backend slurm
  CLI::Option* jobs_flag = nullptr;
  std::string collect;  // --collect DIR
  std::string status;   // --status DIR
};

// A sweep file read, checked and planned: what either backend runs.
struct Prepared {
  SweepSpec spec;
  std::string out;
  std::vector<SweepRun> plan;
  std::vector<uint64_t> expected_rounds;
  std::vector<PlannedTask> tasks;
};

// Loads and plans the sweep file; every condition's config is checked before anything starts, so
// a typo fails in a second, not after the first hour. Returns 0 or the exit code.
int prepare(const SweepOptions& o, Prepared* p) {
  try {
    p->spec = load_sweep(o.file);
  } catch (const SweepError& e) {
    std::fprintf(stderr, "pursuit sweep: %s\n", e.what());
    return 2;
  }
  const SweepSpec& spec = p->spec;
  p->out = o.out.empty() ? "runs/sweep-" + spec.name + "-" + now_stamp() : o.out;
  const std::string exe = executable_dir() + "/pursuit";
  p->plan = plan_runs(spec, fs::absolute(p->out).lexically_normal().string(), exe);
  const std::vector<SweepRun>& plan = p->plan;
  // The effective config also tells how many rounds each run will train.
  std::vector<uint64_t>& expected_rounds = p->expected_rounds;
  expected_rounds.assign(plan.size(), 0);
  for (std::size_t i = 0; i < plan.size(); ++i) {
    if (i > 0 && plan[i].condition == plan[i - 1].condition) {
      expected_rounds[i] = expected_rounds[i - 1];
      continue;
    }
    try {
      const ExperimentConfig c = load_config(spec.config, as_sets(plan[i].overrides));
      if (spec.rounds) {
        expected_rounds[i] = *spec.rounds;
      } else if (const auto r = toml_integer_at(to_toml(c), "run.rounds")) {
        expected_rounds[i] = static_cast<uint64_t>(std::max<int64_t>(0, *r));
      }
    } catch (const std::exception& e) {
      std::fprintf(stderr, "pursuit sweep: %s: condition %s: %s\n", o.file.c_str(), plan[i].condition.c_str(),
                   e.what());
      return 2;
    }
  }
  for (std::size_t i = 0; i < plan.size(); ++i) {
    p->tasks.push_back(PlannedTask{i + 1, plan[i].condition, plan[i].seed, expected_rounds[i], plan[i].dir,
                                   plan[i].log});
  }
  return 0;
}

// The sweep folder both backends start from: logs/, sweep.toml, commands.txt (one line per run,
// the single source of what runs) and plan.tsv (what each line is). Returns 0 or the exit code.
// The sweep folder, held in *hold for as long as the caller keeps it: one sweep at a time in a
// folder (two would run the same runs into the same run folders, each reading the other's files
// as its own).
int write_folder(const SweepOptions& o, const Prepared& p, std::optional<FolderHold>* hold) {
  std::error_code ec;
  fs::create_directories(fs::path(p.out) / "logs", ec);
  if (ec) {
    std::fprintf(stderr, "pursuit sweep: %s: %s\n", p.out.c_str(), ec.message().c_str());
    return 2;
  }
  try {
    hold->emplace(p.out);
  } catch (const std::runtime_error& e) {
    std::fprintf(stderr, "pursuit sweep: --out %s\n", e.what());
    return 2;
  }
  // The copy keeps the original's relative paths: say where they resolve from. A sweep run from the
  // copy itself (--resume of OUT/sweep.toml) keeps the origin the copy already names.
  const fs::path copy = fs::path(p.out) / "sweep.toml";
  if (!fs::equivalent(o.file, copy, ec)) {
    fs::copy_file(o.file, copy, fs::copy_options::overwrite_existing, ec);
    fs::path origin = fs::absolute(sweep_base_dir(o.file)).lexically_normal();
    if (!origin.has_filename() && origin != origin.root_path()) origin = origin.parent_path();  // "/a/b/" -> "/a/b"
    std::ofstream(fs::path(p.out) / kSweepOriginFile, std::ios::trunc) << origin.string() << '\n';
  }
  {
    std::ofstream cmds(fs::path(p.out) / "commands.txt");
    for (const SweepRun& r : p.plan) cmds << shell_line(r.argv) << '\n';
    if (!cmds.flush()) {
      std::fprintf(stderr, "pursuit sweep: %s/commands.txt: cannot write\n", p.out.c_str());
      return 2;
    }
  }
  try {
    write_plan_tsv((fs::path(p.out) / "plan.tsv").string(), p.plan, p.expected_rounds);
  } catch (const SweepError& e) {
    std::fprintf(stderr, "pursuit sweep: %s\n", e.what());
    return 2;
  }
  return 0;
}

void write_exit_code(const std::string& out, std::size_t task, int code) {
  std::error_code ec;
  fs::create_directories(fs::path(out) / "exit", ec);
  std::ofstream f(fs::path(out) / "exit" / std::to_string(task), std::ios::trunc);
  f << code << '\n';
}

// The Slurm output files of task `task` in out/slurm (one per submission of it).
std::vector<std::string> slurm_outputs(const std::string& out, std::size_t task) {
  std::vector<std::string> found;
  std::error_code ec;
  const std::string tail = "_" + std::to_string(task) + ".out";
  for (const auto& e : fs::directory_iterator(fs::path(out) / "slurm", ec)) {
    const std::string name = e.path().filename().string();
    if (name.size() > tail.size() && name.compare(name.size() - tail.size(), tail.size(), tail) == 0) {
      found.push_back(e.path().string());
    }
  }
  std::sort(found.begin(), found.end());
  return found;
}

// Reads the finished runs of `tasks` (exit_codes[i] < 0: not finished, left out), writes runs.csv,
// aggregate.csv, curves.csv and the plots into `out`, prints the table. Returns 1 if a run failed,
// is missing or could not be read, else 0. `elapsed` < 0: not printed.
int write_results(const std::string& out, const std::vector<PlannedTask>& tasks, const std::vector<int>& exit_codes,
                  std::size_t failed, std::size_t missing, double elapsed) {
  std::vector<RunOutcome> outcomes;
  int read_errors = 0;
  for (std::size_t i = 0; i < tasks.size(); ++i) {
    if (exit_codes[i] < 0) continue;
    outcomes.push_back(read_run(tasks[i].dir, tasks[i].condition, tasks[i].seed, exit_codes[i]));
    if (exit_codes[i] == 0 && !outcomes.back().error.empty()) {
      ++read_errors;
      std::fprintf(stderr, "pursuit sweep: %s\n", outcomes.back().error.c_str());
    }
  }
  const std::vector<AggregateRow> rows = aggregate_checkpoints(outcomes);
  const std::vector<CurvePoint> curves = capture_curves(outcomes);
  try {
    write_runs_csv((fs::path(out) / "runs.csv").string(), outcomes);
    write_aggregate_csv((fs::path(out) / "aggregate.csv").string(), rows);
    write_curves_csv((fs::path(out) / "curves.csv").string(), curves);
  } catch (const SweepError& e) {
    std::fprintf(stderr, "pursuit sweep: %s\n", e.what());
    return 1;
  }
  const std::string plot_problem = plot_sweep(out, curves, rows, find_plots_dir(executable_dir()), outcomes);
  if (!plot_problem.empty()) std::fprintf(stderr, "pursuit sweep: plots: %s\n", plot_problem.c_str());

  std::printf("%-40s %10s %5s  %-24s  %-24s\n", "condition", "checkpoint", "seeds", "eval capture rate [95% t]",
              "train capture rate [95% t]");
  for (const AggregateRow& r : rows) {
    std::printf("%-40s %10llu %5zu  %-24s  %-24s\n", r.condition.c_str(), static_cast<unsigned long long>(r.checkpoint),
                r.seeds, interval_text(r.eval).c_str(), interval_text(r.train).c_str());
  }
  const std::string missing_text = missing ? ", " + std::to_string(missing) + " not finished" : "";
  const std::string elapsed_text = elapsed >= 0 ? ", " + duration_text(elapsed) : "";
  std::printf("%zu runs, %zu failed%s%s; results in %s\n", outcomes.size(), failed, missing_text.c_str(),
              elapsed_text.c_str(), out.c_str());
  return (failed > 0 || missing > 0 || read_errors > 0) ? 1 : 0;
}

// The plan.tsv of sweep folder `out`, its run folders made those inside `out` (a copied or moved
// folder names the original's). False after a one-line error naming `flag`.
bool read_sweep_plan(const std::string& out, const char* flag, std::vector<PlannedTask>* tasks) {
  try {
    *tasks = read_plan_tsv((fs::path(out) / "plan.tsv").string());
  } catch (const SweepError& e) {
    std::fprintf(stderr, "pursuit sweep %s: %s\n", flag, e.what());
    return false;
  }
  if (rebase_plan(tasks, out)) {
    std::fprintf(stderr,
                 "pursuit sweep %s: plan.tsv names run folders outside %s (a copied or moved sweep folder): reading "
                 "those inside it\n",
                 flag, out.c_str());
  }
  return true;
}

// pursuit sweep --collect DIR: the results of whatever finished; failed and missing runs named.
int collect_sweep(const std::string& out) {
  std::vector<PlannedTask> tasks;
  if (!read_sweep_plan(out, "--collect", &tasks)) return 2;
  std::vector<int> codes;
  std::size_t failed = 0, missing = 0;
  for (const PlannedTask& t : tasks) {
    codes.push_back(task_exit_code(out, t));
    if (codes.back() == 0) continue;
    const std::vector<std::string> slurm = slurm_outputs(out, t.task);
    if (codes.back() > 0) {
      ++failed;
      const std::string bad_file = exit_file_problem(out, t.task);
      const std::string how = bad_file.empty() ? "exit " + std::to_string(codes.back())
                                               : bad_file + ": killed while writing it?";
      std::fprintf(stderr, "pursuit sweep: task %zu (%s seed %llu) failed (%s): see %s%s%s\n", t.task,
                   t.condition.c_str(), static_cast<unsigned long long>(t.seed), how.c_str(), t.log.c_str(),
                   slurm.empty() ? "" : " and ", slurm.empty() ? "" : slurm.back().c_str());
    } else {
      ++missing;
      std::fprintf(stderr,
                   "pursuit sweep: task %zu (%s seed %llu) has not finished (not run yet, running, stopped, or "
                   "killed by a time limit or node failure)%s%s\n",
                   t.task, t.condition.c_str(), static_cast<unsigned long long>(t.seed),
                   slurm.empty() ? "" : ": see ", slurm.empty() ? "" : slurm.back().c_str());
    }
  }
  const int rc = write_results(out, tasks, codes, failed, missing, -1.0);
  if (failed + missing > 0) {
    std::error_code ec;
    const bool on_slurm = fs::is_directory(fs::path(out) / "slurm", ec);
    std::fprintf(stderr, "pursuit sweep: to rerun what has no results: pursuit sweep SWEEP.toml%s --resume --out %s\n",
                 on_slurm ? " --backend slurm" : "", out.c_str());
  }
  return rc;
}

// pursuit sweep --status DIR: one progress line from the exit codes and rounds already written.
int sweep_status(const std::string& out) {
  std::vector<PlannedTask> tasks;
  if (!read_sweep_plan(out, "--status", &tasks)) return 2;
  std::size_t done = 0, failed = 0;
  uint64_t rounds = 0, total = 0;
  bool total_known = true;
  for (const PlannedTask& t : tasks) {
    const int code = task_exit_code(out, t);
    if (code >= 0) ++done;
    if (code > 0) ++failed;
    RoundsTail tail((fs::path(t.dir) / "rounds.csv").string());
    rounds += tail.update();
    total += t.rounds;
    if (t.rounds == 0) total_known = false;
  }
  const std::string failed_text = failed ? " (" + std::to_string(failed) + " failed)" : "";
  const std::string total_text = total_known ? "/" + std::to_string(total) : "";
  std::printf("sweep %s: runs %zu/%zu done%s, rounds %llu%s\n", out.c_str(), done, tasks.size(),
              failed_text.c_str(), static_cast<unsigned long long>(rounds), total_text.c_str());
  return 0;
}

// --backend slurm: the folder, the two scripts, and their submission.
int submit_sweep(const SweepOptions& o, const Prepared& p) {
  const std::string problem = check_slurm_options(o.slurm);
  if (!problem.empty()) {
    std::fprintf(stderr, "pursuit sweep: %s\n", problem.c_str());
    return 2;
  }
  const std::string out = fs::absolute(p.out).lexically_normal().string();
  for (char c : out) {
    if (std::isspace(static_cast<unsigned char>(c))) {
      std::fprintf(stderr, "pursuit sweep: --out %s: Slurm's #SBATCH lines cannot hold a path with spaces\n",
                   out.c_str());
      return 2;
    }
  }
  std::vector<std::size_t> array;
  for (std::size_t i = 0; i < p.tasks.size(); ++i) {
    if (!o.resume || on_resume(out, p.tasks[i].task, p.plan[i], p.spec) != OnResume::kKeep) {
      array.push_back(p.tasks[i].task);
    }
  }
  if (array.empty()) {
    std::printf("all %zu runs of %s have results; nothing to resubmit (pursuit sweep --collect %s)\n",
                p.tasks.size(), out.c_str(), out.c_str());
    return 0;
  }
  const std::string job_name = "pursuit-" + p.spec.name;
  const std::string exe = executable_dir() + "/pursuit";
  const std::string array_text = array_spec(array, o.slurm.throttle);
  const std::string array_script = sweep_array_script(o.slurm, out, job_name, array_text);
  const std::string collect_script = sweep_collect_script(o.slurm, out, job_name, exe);
  const fs::path array_path = fs::path(out) / "slurm" / "sweep.sbatch";
  const fs::path collect_path = fs::path(out) / "slurm" / "collect.sbatch";
  if (o.dry_run) {
    std::printf("# %s\n%s\n# %s (submitted with --dependency=afterany:<the array job>)\n%s",
                array_path.string().c_str(), array_script.c_str(), collect_path.string().c_str(),
                collect_script.c_str());
    return 0;
  }
  if (find_on_path("sbatch").empty()) {
    std::fprintf(stderr,
                 "pursuit sweep: sbatch: not found on PATH (--backend slurm submits with Slurm's sbatch; load "
                 "the site's Slurm module, or --dry-run to print the script)\n");
    return 2;
  }
  if (access(exe.c_str(), X_OK) != 0) {
    std::fprintf(stderr, "pursuit sweep: %s: not an executable (build the pursuit target)\n", exe.c_str());
    return 2;
  }
  std::optional<FolderHold> hold;
  if (const int rc = write_folder(o, p, &hold)) return rc;
  for (const std::size_t task : array) {
    const SweepRun& r = p.plan[task - 1];
    if (const std::string e = write_run_fingerprint(r, run_fingerprint(r, p.spec)); !e.empty()) {
      std::fprintf(stderr, "pursuit sweep: %s\n", e.c_str());
      return 2;
    }
  }
  std::error_code ec;
  fs::create_directories(fs::path(out) / "slurm", ec);
  for (const auto& [path, text] : {std::pair{array_path, array_script}, std::pair{collect_path, collect_script}}) {
    std::ofstream f(path, std::ios::trunc);
    f << text;
    if (!f.flush()) {
      std::fprintf(stderr, "pursuit sweep: %s: cannot write\n", path.string().c_str());
      return 2;
    }
    fs::permissions(path, fs::perms::owner_exec | fs::perms::group_exec, fs::perm_options::add, ec);
  }
  std::string job, collect_job;
  try {
    job = submit_sbatch({array_path.string()});
    collect_job = submit_sbatch({"--dependency=afterany:" + job, collect_path.string()});
  } catch (const std::exception& e) {
    const std::string note = job.empty() ? "" : " (array job " + job + " was submitted; scancel " + job + " drops it)";
    std::fprintf(stderr, "pursuit sweep: %s%s\n", e.what(), note.c_str());
    return 2;
  }
  {
    std::ofstream jobs(fs::path(out) / "slurm" / "jobs.txt", std::ios::app);
    jobs << job << " array " << array_text << "\n" << collect_job << " collect\n";
  }
  std::printf("pursuit sweep %s: %zu runs as Slurm array job %s, collected by job %s once it is over\n",
              p.spec.name.c_str(), array.size(), job.c_str(), collect_job.c_str());
  std::printf("  follow it:  squeue -j %s,%s   and   %s sweep --status %s\n", job.c_str(), collect_job.c_str(),
              exe.c_str(), out.c_str());
  std::printf("  results:    %s/aggregate.csv when job %s is done (or %s sweep --collect %s at any time)\n",
              out.c_str(), collect_job.c_str(), exe.c_str(), out.c_str());
  std::fflush(stdout);
  return 0;
}


// Where one planned run stands.
struct RunSlot {
  enum class State { kPending, kRunning, kDone, kSkipped, kStopped };
  State state = State::kPending;
  std::size_t child = 0;
  int exit_code = -1;  // -1: never ran (stopped first)
  std::unique_ptr<RoundsTail> counter;
  std::optional<DomainLease> domain;  // a distributed run's, held by the sweep while it runs
};

// A distributed run is over: a run that ended by a signal may not have cleaned its domain's port
// files (its robots, told by their parent's death, leave a moment later), so the sweep waits a
// bounded while for them and removes what nobody holds; then gives the domain back.
void release_domain(RunSlot* slot) {
  if (!slot->domain) return;
  if (slot->exit_code >= 128) {
    const int d = slot->domain->domain();
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    const auto any_held = [d] {
      const std::set<std::string> in_use = shm_files_in_use();
      for (const std::string& f : domain_port_files(d)) {
        if (in_use.count(f)) return true;
      }
      return false;
    };
    while (any_held() && std::chrono::steady_clock::now() < until) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));  // polling the robots' exit
    }
    remove_unused_port_files(d);
  }
  slot->domain.reset();
}

int run_sweep(const SweepOptions& o) {
  if (!o.collect.empty()) return collect_sweep(o.collect);
  if (!o.status.empty()) return sweep_status(o.status);
  if (o.file.empty()) {
    std::fprintf(stderr, "pursuit sweep: FILE: a sweep file is needed (or --collect DIR, --status DIR)\n");
    return 2;
  }
  if (o.backend != "slurm") {
    for (const CLI::Option* f : o.slurm_flags) {
      if (f->count() > 0) {
        std::fprintf(stderr, "pursuit sweep: %s: only with --backend slurm\n", f->get_name().c_str());
        return 2;
      }
    }
  } else if (o.jobs_flag && o.jobs_flag->count() > 0) {
    std::fprintf(stderr, "pursuit sweep: --jobs: the local backend's; with --backend slurm use --throttle\n");
    return 2;
  }
  Prepared p;
  if (const int rc = prepare(o, &p)) return rc;
  if (o.backend == "slurm") return submit_sweep(o, p);
  const SweepSpec& spec = p.spec;
  const std::string& out = p.out;
  const std::vector<SweepRun>& plan = p.plan;
  const std::vector<uint64_t>& expected_rounds = p.expected_rounds;
  const std::string exe = executable_dir() + "/pursuit";
  if (o.dry_run) {
    for (const SweepRun& r : plan) std::printf("%s\n", shell_line(r.argv).c_str());
    return 0;
  }
  if (access(exe.c_str(), X_OK) != 0) {
    std::fprintf(stderr, "pursuit sweep: %s: not an executable (build the pursuit target)\n", exe.c_str());
    return 2;
  }
  std::optional<FolderHold> hold;
  if (const int rc = write_folder(o, p, &hold)) return rc;
  std::error_code ec;

  const unsigned jobs = o.jobs > 0 ? o.jobs : std::max(1u, std::thread::hardware_concurrency());
  std::fprintf(stderr, "pursuit sweep %s: %zu conditions x %zu seeds = %zu runs (%s), %u at a time, into %s\n",
               spec.name.c_str(), spec.conditions.size(), spec.seeds.size(), plan.size(), spec.mode.c_str(), jobs,
               out.c_str());
  install_signals();
  const bool tty = isatty(STDERR_FILENO) == 1;
  uint64_t total_rounds = 0;
  bool total_known = true;
  for (uint64_t r : expected_rounds) {
    total_rounds += r;
    if (r == 0) total_known = false;
  }

  ProcessGroup group;
  std::vector<RunSlot> slots(plan.size());
  std::size_t next = 0, running = 0, failed = 0, finished_now = 0;
  uint64_t rounds_at_start = 0;  // of resumed runs: not work of this session
  const auto start = std::chrono::steady_clock::now();
  auto last_print = start - std::chrono::hours(1);
  bool line_open = false;
  auto end_line = [&] {
    if (line_open) std::fputc('\n', stderr);
    line_open = false;
  };

  while ((next < plan.size() || running > 0) && !g_stop.load()) {
    while (running < jobs && next < plan.size()) {
      const SweepRun& r = plan[next];
      RunSlot& slot = slots[next];
      slot.counter = std::make_unique<RoundsTail>((fs::path(r.dir) / "rounds.csv").string());
      // Kept on --resume: a run that finished (not one stopped part-way, whose summary says so),
      // and is still the run the sweep file asks for.
      const OnResume resume = o.resume ? on_resume(out, next + 1, r, spec) : OnResume::kRun;
      if (resume == OnResume::kChanged) {
        end_line();
        std::fprintf(stderr,
                     "pursuit sweep: %s seed %llu: finished, but its sweep-run.txt is missing or is not "
                     "what the sweep file now asks: running it again\n",
                     r.condition.c_str(), static_cast<unsigned long long>(r.seed));
      }
      if (resume == OnResume::kKeep) {
        write_exit_code(out, next + 1, 0);
        slot.state = RunSlot::State::kSkipped;
        slot.exit_code = 0;
        rounds_at_start += slot.counter->update();
      } else {
        fs::remove(fs::path(r.dir) / "rounds.csv", ec);  // --fresh restarts it; do not count the old one
        fs::remove(fs::path(out) / "exit" / std::to_string(next + 1), ec);
        if (const std::string e = write_run_fingerprint(r, run_fingerprint(r, spec)); !e.empty()) {
          end_line();
          std::fprintf(stderr, "pursuit sweep: %s\n", e.c_str());
        }
        try {
          std::vector<std::string> argv = r.argv;
          if (spec.mode == "distributed") {
            // Leased here rather than by the run, so that the sweep knows whose files are whose.
            argv.insert(argv.end(), {"--domain", std::to_string(slot.domain.emplace().domain())});
          }
          slot.child = group.spawn(r.condition + "/seed-" + std::to_string(r.seed), argv, r.log);
          slot.state = RunSlot::State::kRunning;
          ++running;
        } catch (const std::exception& e) {
          end_line();
          std::fprintf(stderr, "pursuit sweep: %s seed %llu: %s\n", r.condition.c_str(),
                       static_cast<unsigned long long>(r.seed), e.what());
          slot.state = RunSlot::State::kDone;
          slot.exit_code = 127;
          write_exit_code(out, next + 1, slot.exit_code);
          ++failed;
        }
      }
      ++next;
    }
    group.poll();
    uint64_t rounds_done = 0;
    std::size_t done = 0;
    for (std::size_t i = 0; i < slots.size(); ++i) {
      RunSlot& s = slots[i];
      if (s.state == RunSlot::State::kRunning && !group.child(s.child).running) {
        s.exit_code = group.child(s.child).exit_code;
        // 130: the run was stopped by a signal of its own (not finished, not failed).
        s.state = s.exit_code == 130 ? RunSlot::State::kStopped : RunSlot::State::kDone;
        write_exit_code(out, i + 1, s.exit_code);
        release_domain(&s);
        --running;
        ++finished_now;
        if (s.state == RunSlot::State::kStopped) {
          end_line();
          std::fprintf(stderr, "pursuit sweep: run %s seed %llu was stopped by a signal (not finished): see %s\n",
                       plan[i].condition.c_str(), static_cast<unsigned long long>(plan[i].seed), plan[i].log.c_str());
        } else if (s.exit_code != 0) {
          ++failed;
          end_line();
          std::fprintf(stderr, "pursuit sweep: run %s seed %llu failed (exit %d): see %s\n", plan[i].condition.c_str(),
                       static_cast<unsigned long long>(plan[i].seed), s.exit_code, plan[i].log.c_str());
        }
      }
      if (s.counter && s.state != RunSlot::State::kPending) {
        rounds_done += s.state == RunSlot::State::kSkipped ? s.counter->train() : s.counter->update();
      }
      if (s.state != RunSlot::State::kPending && s.state != RunSlot::State::kRunning) ++done;
    }
    const auto now = std::chrono::steady_clock::now();
    if (now - last_print >= std::chrono::milliseconds(tty ? 500 : 30000)) {
      last_print = now;
      const double elapsed = std::chrono::duration<double>(now - start).count();
      const double work = static_cast<double>(rounds_done - rounds_at_start);
      double eta = NAN;
      if (total_known && work > 0) {
        eta = elapsed * static_cast<double>(total_rounds - std::min(total_rounds, rounds_done)) / work;
      } else if (finished_now > 0) {
        eta = elapsed * static_cast<double>(plan.size() - done) / static_cast<double>(finished_now);
      }
      std::string rounds = std::to_string(rounds_done);
      if (total_known) rounds += "/" + std::to_string(total_rounds);
      std::fprintf(stderr, "%ssweep: runs %zu/%zu done (%zu running%s), rounds %s, elapsed %s, ETA %s%s",
                   tty ? "\r" : "", done, plan.size(), running,
                   failed ? (", " + std::to_string(failed) + " failed").c_str() : "", rounds.c_str(),
                   duration_text(elapsed).c_str(), duration_text(eta).c_str(), tty ? "   " : "\n");
      line_open = tty;
    }
    if (next < plan.size() || running > 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(200));  // polling children, not ordering
    }
  }
  end_line();
  const bool stopped = g_stop.load();
  if (stopped) {
    std::fprintf(stderr, "pursuit sweep: stopping the running runs\n");
    group.stop_all();
    for (std::size_t i = 0; i < slots.size(); ++i) {
      RunSlot& s = slots[i];
      if (s.state != RunSlot::State::kRunning) continue;
      s.exit_code = group.child(s.child).exit_code;
      release_domain(&s);
      if (s.exit_code == 0 && run_finished(plan[i].dir)) {
        // It ended on its own between the last poll and the stop.
        s.state = RunSlot::State::kDone;
        write_exit_code(out, i + 1, 0);
      } else {
        // Stopped part-way: what it did is in its folder, but it is not finished (no exit file,
        // so --collect says so and --resume runs it again).
        s.state = RunSlot::State::kStopped;
      }
    }
  }

  std::vector<int> codes;
  std::size_t unfinished = 0;
  for (const RunSlot& slot : slots) {
    const bool finished = slot.state == RunSlot::State::kDone || slot.state == RunSlot::State::kSkipped;
    codes.push_back(finished ? slot.exit_code : -1);
    if (!finished) ++unfinished;
  }
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const int rc = write_results(out, p.tasks, codes, failed, unfinished, elapsed);
  return (rc != 0 || stopped) ? 1 : 0;
}

}  // namespace

Command add_sweep_command(CLI::App& sub) {
  auto o = std::make_shared<SweepOptions>();
  CLI::Option* file = sub.add_option("FILE", o->file, "sweep file (TOML; format below)");
  o->jobs_flag = sub.add_option("--jobs,-j", o->jobs, "runs at a time, local backend (default: the number of cores)");
  CLI::Option* backend =
      sub.add_option("--backend", o->backend,
                     "where the runs run: local (this machine, J at a time) | slurm (an sbatch array job)")
          ->check(CLI::IsMember({"local", "slurm"}));
  o->slurm_flags.push_back(sub.add_option("--partition", o->slurm.partition, "Slurm partition (default: the site's)"));
  o->slurm_flags.push_back(sub.add_option("--account", o->slurm.account, "Slurm account (default: the user's)"));
  o->slurm_flags.push_back(sub.add_option("--time", o->slurm.time, "Slurm time limit of each run (e.g. 30, 2:00:00)"));
  o->slurm_flags.push_back(sub.add_option("--cpus-per-task", o->slurm.cpus_per_task, "Slurm CPUs of each run")
                               ->check(CLI::PositiveNumber));
  o->slurm_flags.push_back(sub.add_option("--throttle", o->slurm.throttle, "at most N runs at once (Slurm's %N)")
                               ->check(CLI::PositiveNumber));
  CLI::Option* collect = sub.add_option("--collect", o->collect,
                                        "DIR: write runs.csv, aggregate.csv, curves.csv and plots of a sweep folder "
                                        "from the runs that finished, naming failed and missing ones");
  CLI::Option* status =
      sub.add_option("--status", o->status, "DIR: one progress line of a sweep folder (runs done, rounds written)");
  std::vector<CLI::Option*> running{file, o->jobs_flag, backend};
  running.insert(running.end(), o->slurm_flags.begin(), o->slurm_flags.end());
  running.push_back(sub.add_option("--out", o->out, "output folder (default: runs/sweep-<name>-<time>)"));
  running.push_back(sub.add_flag(
      "--dry-run", o->dry_run,
      "check every condition's config and print the run commands (slurm: the sbatch scripts), run nothing"));
  running.push_back(sub.add_flag("--resume", o->resume,
                                 "keep runs that finished (a summary.json not marked stopped, same --out) and run "
                                 "the others again; slurm: resubmit only those"));
  // --collect and --status read a sweep folder and run nothing: a sweep file or a flag of running
  // beside them would be ignored, so it is refused ("--collect excludes --jobs").
  collect->excludes(status);
  for (CLI::Option* opt : running) {
    collect->excludes(opt);
    status->excludes(opt);
  }
  sub.footer(kSweepFormat);
  return [o] { return run_sweep(*o); };
}

}  // namespace pursuit::tools
