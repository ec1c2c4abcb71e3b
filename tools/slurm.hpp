#pragma once
// The Slurm back end: the sbatch scripts a sweep or a multi-node experiment is submitted with, and
// the few calls to Slurm's own commands (sbatch). Slurm does the scheduling, throttling (%N),
// time limits and requeueing; this file only writes what Slurm reads. The text builders are pure,
// so the scripts are testable without a cluster.

#include <cstddef>
#include <string>
#include <vector>

namespace pursuit::tools {

/// What the user asks of Slurm for each job (flags of `pursuit sweep --backend slurm` and
/// `pursuit slurm-run`); empty or 0 = not written, Slurm's (or the site's) default applies.
struct SlurmOptions {
  std::string partition;       // --partition
  std::string time;            // --time, per array task (or for the whole slurm-run job)
  unsigned cpus_per_task = 0;  // --cpus-per-task
  unsigned throttle = 0;       // at most this many array tasks at once (--array=...%N)
  std::string account;         // --account
};

/// One line naming the culprit flag if `o` holds something Slurm would reject ("" if fine).
std::string check_slurm_options(const SlurmOptions& o);

/// The --array value for the 1-based task indices `tasks` (ascending): runs compressed to "a-b",
/// joined by commas, then "%N" when throttled. "1-4%2", "2,5-7".
std::string array_spec(const std::vector<std::size_t>& tasks, unsigned throttle);

/// The array job of a sweep in `out_dir`: task i runs line i of commands.txt exactly, its output
/// appended to the run's log (column 6 of plan.tsv), its exit code into exit/<i>.
std::string sweep_array_script(const SlurmOptions& o, const std::string& out_dir, const std::string& job_name,
                               const std::string& array);
/// The job that collects the sweep in `out_dir` once the array is over (submitted with
/// --dependency=afterany:<array job>): `pursuit sweep --collect out_dir`.
std::string sweep_collect_script(const SlurmOptions& o, const std::string& out_dir, const std::string& job_name,
                                 const std::string& pursuit_exe);

/// The batch script of one multi-node experiment: `ntasks` tasks (world, escapee, chasers), the
/// batch step (on the first node) runs `run_line` (a `pursuit slurm-run ...` command line).
std::string slurm_run_script(const SlurmOptions& o, const std::string& out_dir, const std::string& job_name,
                             int ntasks, const std::string& run_line);

/// One program of a multi-program step: its task number and command line.
struct SlurmTask {
  int task = 0;
  std::vector<std::string> argv;
};
/// The `srun --multi-prog` file for `tasks` (one line each: "N command args").
std::string multi_prog_file(const std::vector<SlurmTask>& tasks);

/// The job id in `sbatch --parsable` output ("123" or "123;cluster"); "" if there is none.
std::string parse_job_id(const std::string& sbatch_output);

/// The full path of `program` on $PATH, or "" if it is not there.
std::string find_on_path(const std::string& program);

/// Runs `sbatch --parsable ARGS...` and returns the job id; throws std::runtime_error with one line
/// (sbatch missing, or its own error message) if it does not submit.
std::string submit_sbatch(const std::vector<std::string>& args);

}  // namespace pursuit::tools
