#pragma once
// A single-node Slurm cluster for tests, from Debian's packages (munge, slurmctld, slurmd): its own
// munge key and socket, a slurm.conf with absolute paths, its own ports and state folders, all in
// one temporary folder. The daemons are this process's children; stop() ends them and every job
// step they started, and the folder goes with the object.

#include <sys/types.h>

#include <chrono>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

namespace pursuit::testing {

/// One munged + slurmctld + slurmd, started by start() and stopped by stop() or the destructor.
class SlurmCluster {
 public:
  SlurmCluster() = default;
  ~SlurmCluster();
  SlurmCluster(const SlurmCluster&) = delete;
  SlurmCluster& operator=(const SlurmCluster&) = delete;

  /// Why this machine cannot run one ("" if it can): root, and munged, slurmctld, slurmd, sbatch.
  static std::string unavailable();
  /// Writes the config under `dir` (created) and starts the daemons; returns "" or what failed.
  std::string start(const std::filesystem::path& dir, int cpus);
  /// Waits (polling sinfo, at most `bound`) until the node is idle; false if it never was.
  bool wait_idle(std::chrono::seconds bound);
  /// Waits (polling squeue, at most `bound`) until none of `jobs` is queued or running.
  bool wait_jobs_done(const std::vector<std::string>& jobs, std::chrono::seconds bound);
  /// Cancels every job, stops the daemons (SIGTERM, then SIGKILL), ends job steps they left.
  void stop();

  /// The slurm.conf path: SLURM_CONF for the client commands.
  std::string conf() const { return conf_.string(); }
  /// Runs `command` with SLURM_CONF set to this cluster; returns its stdout.
  std::string run(const std::string& command, int* exit_code = nullptr) const;
  /// The daemons' logs, for failure messages.
  std::string logs() const;

 private:
  pid_t spawn(const std::vector<std::string>& argv, const std::filesystem::path& log);

  std::filesystem::path dir_;
  std::filesystem::path conf_;
  std::vector<pid_t> daemons_;  // munged, slurmctld, slurmd
};

/// The pids of the running slurmstepd processes of the cluster whose folder is `dir`.
std::set<pid_t> slurmstepd_pids_of(const std::filesystem::path& dir);

}  // namespace pursuit::testing
