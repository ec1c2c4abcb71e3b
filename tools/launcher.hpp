#pragma once
// Child processes of `pursuit run` (distributed mode) and of tests: spawn with a log file each,
// watch, stop (SIGTERM, then SIGKILL after a grace period), and remove the Fast DDS shared-memory
// files they left in /dev/shm, and only theirs.

#include <sys/types.h>

#include <chrono>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace pursuit::tools {

/// One child process.
struct Child {
  std::string name;
  pid_t pid = -1;
  bool running = false;
  int exit_code = -1;  // when exited: its code, or 128 + signal
  long max_rss_kb = 0;  // peak resident set size, known once it exited
};

/// A set of children that never outlives its owner: the destructor stops what is still running.
class ProcessGroup {
 public:
  ProcessGroup();
  ~ProcessGroup();
  ProcessGroup(const ProcessGroup&) = delete;
  ProcessGroup& operator=(const ProcessGroup&) = delete;

  /// Starts argv[0] (a path) with stdout and stderr to `log_path` (appended); returns its index.
  std::size_t spawn(const std::string& name, const std::vector<std::string>& argv, const std::string& log_path);
  /// Reaps children that exited (no blocking). Returns true if any is still running.
  bool poll();
  /// Waits at most `timeout` for every child to exit; returns true if all did.
  bool wait_all(std::chrono::milliseconds timeout);
  /// SIGTERM to all running children, SIGKILL to those still running after `grace`.
  void stop_all(std::chrono::milliseconds grace = std::chrono::milliseconds(3000));
  /// Removes the Fast DDS files in /dev/shm that appeared since this group was made and that no
  /// live process holds open (remove_unused_shm_files). Returns the count. With `domain`, also
  /// the port files of that DDS domain that no live process holds, whenever they were made: on a
  /// domain shared with another run, a live peer writing to a port of this run's departed
  /// participants makes its file again, a file the other run counts as older than itself.
  int clean_shm(int domain = -1);

  const std::vector<Child>& children() const { return children_; }
  const Child& child(std::size_t i) const { return children_[i]; }

 private:
  std::vector<Child> children_;
  std::set<std::string> shm_before_;
};

/// The Fast DDS files now in /dev/shm (fastrtps_*, sem.fastrtps_*, fast_datasharing_*).
std::set<std::string> fastdds_shm_files();
/// The shared-memory port files of DDS `domain` now in /dev/shm (fastrtps_port<P> and
/// sem.fastrtps_port<P>_mutex, P in [7400 + 250 * domain, 7400 + 250 * (domain + 1))).
std::set<std::string> domain_port_files(int domain);
/// Removes the Fast DDS files in /dev/shm that are not in `before` and that no live process holds
/// open, looking twice, kShmSettleMs apart: a process of another run that is starting right now
/// creates its files a moment before it maps them, and a file unused at the first look but used at
/// the second is left alone. (Removing such a file cut a starting robot off its shared-memory port,
/// and it never joined.) Returns the count. A
/// process that joined a domain calls it after its participant is gone: writing to peers' ports
/// re-creates their files after they left.
/// With `domain` (>= 0), every port file of that DDS domain counts as new whenever it was made: a
/// process that outlived peers of its domain (a viewer, the last run on a shared domain)
/// re-created their port files by writing to them, under names its `before` already held.
int remove_unused_shm_files(const std::set<std::string>& before, int domain = -1);
/// Time between the two looks of remove_unused_shm_files.
constexpr int kShmSettleMs = 250;
/// Its two looks: the files not in `before` that no live process holds now (with `domain`, every
/// port file of that domain counts as not in `before`) ...
std::set<std::string> unused_shm_files(const std::set<std::string>& before, int domain = -1);
/// ... and, later, the removal of those of `candidates` that still nobody holds. Returns the count.
int remove_still_unused(const std::set<std::string>& candidates);
/// The /dev/shm files some live process has open or mapped.
std::set<std::string> shm_files_in_use();
/// Removes the port files of DDS `domain` (domain_port_files) that no live process holds, at two
/// looks kShmSettleMs apart, and nothing else: not the files that other runs' starting processes
/// make (segments with random names) and map a moment later, which a sweep of every new unused
/// file took from them under load, so that they never joined. Returns the count.
int remove_unused_port_files(int domain);

/// For a process that joins a DDS domain: made before its participant, gone after it, it removes
/// on the way out the domain's unused port files (remove_unused_port_files). A participant that
/// outlives peers of its domain (`pursuit ctl` after the run it stopped) maps their port files, or
/// makes them again, by writing to them; only the process that leaves last can tell they are
/// garbage, and none cleans them after it. Its own files Fast DDS removes. Never throws.
class DomainShmSweep {
 public:
  explicit DomainShmSweep(int domain) : domain_(domain) {}
  ~DomainShmSweep();
  DomainShmSweep(const DomainShmSweep&) = delete;
  DomainShmSweep& operator=(const DomainShmSweep&) = delete;

 private:
  int domain_;
};
/// A DDS domain id in [1, 200] that no other process on this machine holds: an exclusive flock on
/// <dir>/<D>.lock (dir: $PURSUIT_DOMAIN_LOCKS, else <tmp>/pursuit-domains, the folder the tests'
/// leases use too), held until this process exits (the kernel drops it even on a crash). Concurrent
/// runs (a local sweep's J, Slurm array tasks sharing a node) so never share a domain. Falls back to
/// a random id, with a warning on stderr, if the folder cannot be used or all are held for 10 s.
int32_t lease_domain();
/// The lease alone: a held domain, or std::nullopt if the folder cannot be used or every domain
/// stayed held for `timeout`. Each call in a process leases another domain. Thread-safe.
std::optional<int32_t> try_lease_domain(std::chrono::milliseconds timeout);
/// The folder of the running executable (where pursuit-world and the others are built).
std::string executable_dir();
/// The full path of program `name` found on $PATH or in /usr/sbin and /sbin (where iproute2 and
/// nftables live, often not on a user's PATH); "" if there is none.
std::string find_program(const std::string& name);
/// Runs `argv` (argv[0] a path) with its output appended to `log_path`, waiting at most `timeout`;
/// returns its exit code, or -1 if it had to be stopped. No shell: nothing is quoted or expanded.
int run_program(const std::vector<std::string>& argv, const std::string& log_path, std::chrono::milliseconds timeout);
/// Runs `argv` as run_program does (no shell) and puts what it wrote, stdout and stderr together,
/// in `*output`; returns its exit code, or -1 if it had to be stopped. Throws if it cannot start.
int run_program_output(const std::vector<std::string>& argv, std::chrono::milliseconds timeout, std::string* output);

}  // namespace pursuit::tools
