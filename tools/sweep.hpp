#pragma once
// `pursuit sweep`: the sweep file (a grid of experiment conditions over seeds), the plan of child
// runs it stands for, and the aggregation of their run folders into runs.csv, aggregate.csv and
// curves.csv. Pure apart from file reading and writing: no processes are started here (see
// tools/cmd_sweep.cpp), so the parser and the statistics are testable on hand-made folders.

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "tools/statistics.hpp"

namespace pursuit::tools {

/// A bad sweep file: its message is one line naming the file and the key.
class SweepError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// One condition of a sweep: its name (also its folder) and the `KEY=VALUE` overrides that make it.
struct SweepCondition {
  std::string name;
  std::vector<std::string> set;
};

/// A parsed sweep file (format in docs/results.md and `pursuit sweep --help`).
struct SweepSpec {
  std::string name;                 // sweep.name: names the default output folder
  std::string config;               // sweep.config resolved against the sweep file's folder (or profile:NAME; load_sweep makes "" profile:paper)
  std::string mode = "inprocess";   // sweep.mode: inprocess | distributed
  std::vector<uint64_t> seeds;      // sweep.seeds
  std::vector<std::string> set;     // sweep.set: overrides common to every run, applied first
  std::optional<uint64_t> rounds;   // sweep.rounds: `pursuit run --rounds`
  std::optional<uint64_t> eval_rounds;  // sweep.eval_rounds: `pursuit run --eval-rounds`
  std::vector<SweepCondition> conditions;  // from [[condition]] or the product of [grid]
};

/// The most runs (conditions x seeds) one sweep file may ask for: a grid's product grows fast, and
/// beyond this a typo, not a study, is the likely cause. parse_sweep refuses more.
constexpr uint64_t kMaxSweepRuns = 10000;

/// Parses sweep TOML text; `origin` names it in errors, `base_dir` resolves sweep.config.
SweepSpec parse_sweep(const std::string& text, const std::string& origin, const std::string& base_dir);
/// Reads and parses a sweep file.
SweepSpec load_sweep(const std::string& path);
/// The file in a sweep folder that names, as one absolute path, the folder its sweep.toml was
/// copied from: the copy's relative sweep.config resolves from there, as the original's did.
inline constexpr const char* kSweepOriginFile = "sweep-origin.txt";
/// Where the relative paths of sweep file `path` resolve from: its own folder, or for a sweep
/// folder's sweep.toml beside a kSweepOriginFile, the folder that file names.
std::string sweep_base_dir(const std::string& path);

/// One child run of a sweep.
struct SweepRun {
  std::string condition;
  uint64_t seed = 0;
  std::string dir;                // OUT/<condition>/seed-<S>
  std::string log;                // OUT/logs/<condition>-seed-<S>.log
  std::vector<std::string> argv;  // the `pursuit run ...` command line, argv[0] = pursuit_exe
  std::vector<std::string> overrides;  // common then condition overrides (for validation)
};

/// What makes run `r` of `spec` the run it is: its command line (but the program's path) and the
/// text of its base config file (a profile's name stands for itself). Kept as
/// <run dir>/sweep-run.txt when the run starts or is submitted: --resume keeps a finished run only
/// if it is still the same (a sweep file edited since would otherwise keep its old runs).
std::string run_fingerprint(const SweepRun& r, const SweepSpec& spec);
/// Writes run_fingerprint into r.dir; "" or why not, naming the file.
std::string write_run_fingerprint(const SweepRun& r, const std::string& fingerprint);
/// Whether r.dir holds `fingerprint` (false when the file is missing or differs).
bool run_matches(const SweepRun& r, const std::string& fingerprint);

/// What --resume does with run `r` (task `task`, 1-based) of the sweep in `out_dir`: keeps it if it
/// ended with 0, its results are whole (run_finished) and it is still the run `spec` asks for
/// (run_matches); runs it again if it finished as another sweep file asked (kChanged); else runs it.
enum class OnResume { kRun, kKeep, kChanged };
OnResume on_resume(const std::string& out_dir, std::size_t task, const SweepRun& r, const SweepSpec& spec);

/// The runs of `spec` in order (condition-major, then seed), writing under `out_dir`.
std::vector<SweepRun> plan_runs(const SweepSpec& spec, const std::string& out_dir, const std::string& pursuit_exe);
/// One row of a sweep folder's plan.tsv: what task `task` (1-based, = its line of commands.txt)
/// is. Written with commands.txt, read by `pursuit sweep --collect` and the Slurm array script.
struct PlannedTask {
  std::size_t task = 0;
  std::string condition;
  uint64_t seed = 0;
  uint64_t rounds = 0;  // training rounds it is expected to write (0: unknown)
  std::string dir;
  std::string log;
};
/// Writes plan.tsv (tab-separated, a header, then one row per run of `plan` in order).
void write_plan_tsv(const std::string& path, const std::vector<SweepRun>& plan,
                    const std::vector<uint64_t>& expected_rounds);
/// Reads plan.tsv; throws SweepError naming the file and line.
std::vector<PlannedTask> read_plan_tsv(const std::string& path);
/// Whether the run folder `dir` holds its results: a summary.json that parses and was not marked
/// `stopped` (a run stopped by a signal, a time limit or a lost robot keeps what it did, but is not
/// the run that was asked for).
bool run_finished(const std::string& dir);
/// How run `task` (1-based) of the sweep in `out_dir`, in folder `dir`, ended: a failure's code
/// from out_dir/exit/<task> (> 0); 0 if that file says 0 or is missing and run_finished(dir), or
/// if it says 0 beside a summary.json that does not parse (for read_run to name); else -1 (not
/// finished: not run yet, running, stopped or killed). --resume keeps a run only if it is 0 and
/// run_finished.
int run_exit_code(const std::string& out_dir, std::size_t task, const std::string& dir);
/// What is wrong with out_dir/exit/<task> when it is there but does not hold one exit code 0..255
/// (a task killed while writing it, a stray file): "OUT/exit/7 holds \"x\", not an exit code".
/// "" when it is missing or fine. run_exit_code counts such a task as failed (exit 1).
std::string exit_file_problem(const std::string& out_dir, std::size_t task);
/// The folders of `tasks` (read from the plan.tsv of `out_dir`) made those of `out_dir` when they
/// lie elsewhere, as in a sweep folder that was copied or moved: <out_dir>/<condition>/seed-<S>
/// and <out_dir>/logs/<condition>-seed-<S>.log, the layout every sweep writes. True if it moved any.
bool rebase_plan(std::vector<PlannedTask>* tasks, const std::string& out_dir);
/// run_exit_code of a planned task.
int task_exit_code(const std::string& out_dir, const PlannedTask& t);

/// The integer at `dotted_key` ("run.rounds") of TOML text, if the text parses and it is there.
std::optional<int64_t> toml_integer_at(const std::string& toml_text, const std::string& dotted_key);
/// A number as the sweep's CSV and plot data files write it: 6 significant digits, "" for NaN.
std::string format_number(double x);
/// A command line as a shell would take it (words with special characters single-quoted).
std::string shell_line(const std::vector<std::string>& argv);

// ---------- run folders ----------

/// A capture rate over some rounds (one half of a checkpoint).
struct RateStat {
  uint64_t captures = 0;
  uint64_t rounds = 0;
  double rate = 0.0;
  double lo = 0.0;
  double hi = 0.0;
  bool present = false;  // false: the run had no such block (e.g. no evaluation rounds)
};

/// One checkpoint of summary.json: the last 100 training rounds and the greedy evaluation.
struct Checkpoint {
  uint64_t rounds = 0;
  RateStat train;
  RateStat eval;
};

/// What one run folder says.
struct RunOutcome {
  std::string condition;
  uint64_t seed = 0;
  int exit_code = 0;
  std::string dir;
  std::string error;  // why summary.json or rounds.csv could not be read ("" = both fine)
  double cycles_per_second = 0.0;
  std::vector<Checkpoint> checkpoints;
  std::vector<uint8_t> train_captured;  // captured (0/1) of each training round, in order
};

/// Reads `dir`/summary.json and `dir`/rounds.csv; a missing or bad file is noted in `error`.
RunOutcome read_run(const std::string& dir, const std::string& condition, uint64_t seed, int exit_code);
/// The captured column of the training rows of a rounds.csv text, in order; throws SweepError.
std::vector<uint8_t> parse_train_captures(const std::string& csv_text, const std::string& origin);

/// One row of aggregate.csv: a condition at a checkpoint, across seeds.
struct AggregateRow {
  std::string condition;
  uint64_t checkpoint = 0;
  std::size_t seeds = 0;     // seeds that reached this checkpoint
  Interval eval;             // mean eval rate across seeds, 95% t-interval
  Interval train;            // mean train rate across seeds, 95% t-interval
  uint64_t eval_captures = 0;  // pooled over seeds
  uint64_t eval_rounds = 0;
  double pooled_lo = 0.0;    // Wilson interval of the pooled evaluation rounds
  double pooled_hi = 0.0;
};

/// Groups runs by condition (in first-seen order) and checkpoint (ascending).
std::vector<AggregateRow> aggregate_checkpoints(const std::vector<RunOutcome>& runs);

/// One point of curves.csv: the trailing-window training capture rate at a round, across seeds.
struct CurvePoint {
  std::string condition;
  uint64_t round = 0;
  Interval rate;  // rate.n = seeds that trained this far
};

/// For each condition, at rounds step, 2*step, ... (and the last), the mean over seeds of the
/// capture rate of the trailing `window` training rounds (fewer at the start), with a t-interval.
std::vector<CurvePoint> capture_curves(const std::vector<RunOutcome>& runs, uint32_t window = 100,
                                       uint32_t step = 0);
/// The curve step used when `capture_curves` gets step 0: about 500 points per curve.
uint32_t default_curve_step(uint64_t max_rounds);

/// runs.csv: one row per run and checkpoint (a run without checkpoints gets one row).
void write_runs_csv(const std::string& path, const std::vector<RunOutcome>& runs);
/// aggregate.csv.
void write_aggregate_csv(const std::string& path, const std::vector<AggregateRow>& rows);
/// curves.csv.
void write_curves_csv(const std::string& path, const std::vector<CurvePoint>& points);

}  // namespace pursuit::tools
