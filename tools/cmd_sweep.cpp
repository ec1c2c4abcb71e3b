// pursuit sweep: run a grid of experiment conditions over seeds as child `pursuit run` processes,
// J at a time, then aggregate their folders across seeds (runs.csv, aggregate.csv, curves.csv and
// the plots). The file format and the statistics live in tools/sweep.* (so `pursuit` must be built
// with tools/sweep.cpp and toml++).

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "tools/commands.hpp"
#include "tools/config.hpp"
#include "tools/launcher.hpp"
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
  mode = "inprocess"           # or "distributed" (each run on its own random DDS domain)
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
then 1.)";

std::atomic<bool> g_stop{false};

void on_signal(int) { g_stop.store(true); }

void install_signals() {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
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
};

// Where one planned run stands.
struct RunSlot {
  enum class State { kPending, kRunning, kDone, kSkipped };
  State state = State::kPending;
  std::size_t child = 0;
  int exit_code = -1;  // -1: never ran (stopped first)
  std::unique_ptr<RoundsCounter> counter;
};

int run_sweep(const SweepOptions& o) {
  SweepSpec spec;
  try {
    spec = load_sweep(o.file);
  } catch (const SweepError& e) {
    std::fprintf(stderr, "pursuit sweep: %s\n", e.what());
    return 2;
  }
  const std::string out = o.out.empty() ? "runs/sweep-" + spec.name + "-" + now_stamp() : o.out;
  const std::string exe = executable_dir() + "/pursuit";
  const std::vector<SweepRun> plan = plan_runs(spec, fs::absolute(out).lexically_normal().string(), exe);

  // Every condition's config is checked before anything starts, so a typo fails in a second, not
  // after the first hour; the effective config also tells how many rounds each run will train.
  std::vector<uint64_t> expected_rounds(plan.size(), 0);
  for (std::size_t i = 0; i < plan.size(); ++i) {
    if (i > 0 && plan[i].condition == plan[i - 1].condition) {
      expected_rounds[i] = expected_rounds[i - 1];
      continue;
    }
    try {
      const ExperimentConfig c = load_config(spec.config, plan[i].overrides);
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
  if (o.dry_run) {
    for (const SweepRun& r : plan) std::printf("%s\n", shell_line(r.argv).c_str());
    return 0;
  }
  if (access(exe.c_str(), X_OK) != 0) {
    std::fprintf(stderr, "pursuit sweep: %s: not an executable (build the pursuit target)\n", exe.c_str());
    return 2;
  }
  std::error_code ec;
  fs::create_directories(fs::path(out) / "logs", ec);
  if (ec) {
    std::fprintf(stderr, "pursuit sweep: %s: %s\n", out.c_str(), ec.message().c_str());
    return 2;
  }
  fs::copy_file(o.file, fs::path(out) / "sweep.toml", fs::copy_options::overwrite_existing, ec);
  {
    std::ofstream cmds(fs::path(out) / "commands.txt");
    for (const SweepRun& r : plan) cmds << shell_line(r.argv) << '\n';
  }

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
      slot.counter = std::make_unique<RoundsCounter>((fs::path(r.dir) / "rounds.csv").string());
      if (o.resume && fs::is_regular_file(fs::path(r.dir) / "summary.json")) {
        slot.state = RunSlot::State::kSkipped;
        slot.exit_code = 0;
        rounds_at_start += slot.counter->update();
      } else {
        fs::remove(fs::path(r.dir) / "rounds.csv", ec);  // --fresh restarts it; do not count the old one
        try {
          slot.child = group.spawn(r.condition + "/seed-" + std::to_string(r.seed), r.argv, r.log);
          slot.state = RunSlot::State::kRunning;
          ++running;
        } catch (const std::exception& e) {
          end_line();
          std::fprintf(stderr, "pursuit sweep: %s seed %llu: %s\n", r.condition.c_str(),
                       static_cast<unsigned long long>(r.seed), e.what());
          slot.state = RunSlot::State::kDone;
          slot.exit_code = 127;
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
        s.state = RunSlot::State::kDone;
        s.exit_code = group.child(s.child).exit_code;
        --running;
        ++finished_now;
        if (s.exit_code != 0) {
          ++failed;
          end_line();
          std::fprintf(stderr, "pursuit sweep: run %s seed %llu failed (exit %d): see %s\n", plan[i].condition.c_str(),
                       static_cast<unsigned long long>(plan[i].seed), s.exit_code, plan[i].log.c_str());
        }
      }
      if (s.counter && s.state != RunSlot::State::kPending) {
        rounds_done += s.state == RunSlot::State::kSkipped ? s.counter->train_rows() : s.counter->update();
      }
      if (s.state == RunSlot::State::kDone || s.state == RunSlot::State::kSkipped) ++done;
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
    for (RunSlot& s : slots) {
      if (s.state == RunSlot::State::kRunning) {
        s.state = RunSlot::State::kDone;
        s.exit_code = group.child(s.child).exit_code;
      }
    }
  }
  group.clean_shm();

  std::vector<RunOutcome> outcomes;
  int read_errors = 0;
  for (std::size_t i = 0; i < plan.size(); ++i) {
    if (slots[i].state == RunSlot::State::kPending) continue;
    outcomes.push_back(read_run(plan[i].dir, plan[i].condition, plan[i].seed, slots[i].exit_code));
    if (slots[i].exit_code == 0 && !outcomes.back().error.empty()) {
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
  const std::string plot_problem = plot_sweep(out, curves, rows, find_plots_dir(executable_dir()));
  if (!plot_problem.empty()) std::fprintf(stderr, "pursuit sweep: plots: %s\n", plot_problem.c_str());

  std::printf("%-40s %10s %5s  %-24s  %-24s\n", "condition", "checkpoint", "seeds", "eval capture rate [95% t]",
              "train capture rate [95% t]");
  for (const AggregateRow& r : rows) {
    std::printf("%-40s %10llu %5zu  %-24s  %-24s\n", r.condition.c_str(), static_cast<unsigned long long>(r.checkpoint),
                r.seeds, interval_text(r.eval).c_str(), interval_text(r.train).c_str());
  }
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("%zu runs, %zu failed, %s; results in %s\n", outcomes.size(), failed, duration_text(elapsed).c_str(),
              out.c_str());
  return (failed > 0 || read_errors > 0 || stopped) ? 1 : 0;
}

}  // namespace

Command add_sweep_command(CLI::App& sub) {
  auto o = std::make_shared<SweepOptions>();
  sub.add_option("FILE", o->file, "sweep file (TOML; format below)")->required();
  sub.add_option("--jobs,-j", o->jobs, "runs at a time (default: the number of cores)");
  sub.add_option("--out", o->out, "output folder (default: runs/sweep-<name>-<time>)");
  sub.add_flag("--dry-run", o->dry_run, "check every condition's config and print the run commands, run nothing");
  sub.add_flag("--resume", o->resume, "keep runs whose folder already holds summary.json (same --out)");
  sub.footer(kSweepFormat);
  return [o] { return run_sweep(*o); };
}

}  // namespace pursuit::tools
