#pragma once
// Child processes of `pursuit run` (distributed mode) and of tests: spawn with a log file each,
// watch, stop (SIGTERM, then SIGKILL after a grace period), and remove the Fast DDS shared-memory
// files they left in /dev/shm, and only theirs.

#include <signal.h>
#include <sys/types.h>

#include <chrono>
#include <cstdint>
#include <functional>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "bus/atomic_file.hpp"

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
  /// Removes the Fast DDS files in /dev/shm that are this group's (its children's, on DDS
  /// `domain`) and that no live process holds at two looks kShmSettleMs apart
  /// (remove_unused_shm_files with the children's pids). Returns the count.
  int clean_shm(int domain);
  /// The process ids of every child ever spawned, running or not.
  std::vector<pid_t> pids() const;

  const std::vector<Child>& children() const { return children_; }
  /// The Fast DDS files in /dev/shm when the group was made.
  const std::set<std::string>& shm_before() const { return shm_before_; }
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
/// Which Fast DDS files in /dev/shm are garbage of a departed group of processes, told by their
/// names (Fast DDS 2.9.1) and by who holds them now, never by age alone: on a shared host another
/// run's files come and go all the time, and one never held at all is a port's mutex
/// (`sem.fastrtps_port<P>_mutex`, opened only while a port is opened). A sweep that took such
/// a file from a run on another domain let two of its starting processes initialise one port at
/// once, and its robots never joined. So a file is a candidate only if no live process holds it
/// and it is
///  - a port file (`fastrtps_port<P>`, its `_el`/`_sl` locks, its mutex) of DDS `domain` (>= 0),
///    whenever it was made: a participant that outlived its peers re-creates their port files by
///    writing to them, under names `before` may already hold; or
///  - a data-sharing pool (`fast_datasharing_<GUID prefix>_<entity>`) not in `before` whose GUID
///    prefix names one of `pids` (its bytes 4-5 are the writer's process id, low 16 bits); or
///  - a transport segment (`fastrtps_<id>` and its lock `fastrtps_<id>_el`) not in `before` whose
///    pair nobody holds: its owner opens and locks the `_el` file before it makes the segment and
///    holds it until the segment is gone, so an unheld pair is a dead process's (Fast DDS's own
///    test of a zombie segment, as `fastdds shm clean` does).
/// Any other name is left alone. ...
std::set<std::string> unused_shm_files(const std::set<std::string>& before, int domain, const std::vector<pid_t>& pids);
/// ... and, later, the removal of those of `candidates` that still nobody holds (a segment: nor
/// its pair). Returns the count.
int remove_still_unused(const std::set<std::string>& candidates);
/// Both looks, kShmSettleMs apart: a file unused at the first but taken up by the second is kept.
/// A process that joined a domain calls it after its participant is gone. Returns the count.
int remove_unused_shm_files(const std::set<std::string>& before, int domain, const std::vector<pid_t>& pids);
/// The data-sharing pools (`fast_datasharing_*`) not in `before` that no live process holds and
/// whose writer's process (GUID prefix bytes 4-5, the pid's low 16 bits) is alive nowhere on this
/// host: what a writer killed outside any group of ours left, a world task killed by Slurm on the
/// node `pursuit slurm-run` runs on. A pool of a live process, or of a process whose low 16 bits
/// some live process shares, is kept. Both looks, kShmSettleMs apart. Returns the count.
int remove_orphan_pools(const std::set<std::string>& before);
/// What a sweep of the whole host judges by: the Fast DDS files in /dev/shm, those some live
/// process has open or mapped, and the low 16 bits of every live process id.
struct ShmView {
  std::set<std::string> files;
  std::set<std::string> in_use;
  std::set<int> live_pid16;
  /// Whether every process's descriptors and mappings could be read (root): otherwise a port file
  /// another user's process maps looks unheld.
  bool sees_all = true;
};
/// The host as it is now.
ShmView look_at_shm();
/// What `pursuit shm-clean` takes: the files of Fast DDS processes gone from this host, whoever
/// started them (a robot started by hand and killed, a crashed tool), told as unused_shm_files
/// tells them but without a group or a start to go by:
///  - a transport segment pair nobody holds (Fast DDS's own zombie test);
///  - a data-sharing pool nobody holds whose writer's process is alive nowhere on this host;
///  - every port file of a DDS domain none of whose ports (`fastrtps_port<P>`, its `_el`/`_sl`
///    locks, its mutex) anybody holds: no participant of that domain lives here. A domain with one
///    held file keeps all of its files, its mutexes above all (held by nobody between openings).
///    Only when the view `sees_all`: a port's name is used again by the next participant of its
///    id, and one taken while another user's process still maps it would leave that process
///    pushing into a file nobody reads (docs/failures.md, "A newcomer after a kill -9"). Segments
///    and pools are never named again, so taking one a peer still maps costs nothing.
/// Anything else, and ports below 7400, are left alone. Judged from `view` only (a pure function).
std::set<std::string> stale_shm_files(const ShmView& view);
/// One line for a run that starts beside files stale_shm_files(view) would take: how many, and
/// that `pursuit shm-clean` removes them; "" if there are none. Nothing is removed: that is the
/// user's call, and a single look cannot tell a file being taken up from a stale one.
std::string stale_shm_hint(const ShmView& view);
/// Looks twice, kShmSettleMs apart, and removes the files stale at both looks (with `dry_run`,
/// removes nothing). Returns each removed file's name and size in bytes. A process that sees
/// other processes only in its own pid namespace (a container sharing the host's /dev/shm) must
/// not run it: files of processes it cannot see would look dead.
std::vector<std::pair<std::string, std::uintmax_t>> remove_stale_shm_files(bool dry_run);
/// The low 16 bits of every live process id on this host (from /proc).
std::set<int> live_pid16s();
/// Time between the two looks of remove_unused_shm_files.
constexpr int kShmSettleMs = 250;
/// The /dev/shm files some live process has open or mapped.
std::set<std::string> shm_files_in_use();
/// The /dev/shm files process `pid` has open or mapped now (empty if it is gone or not readable).
std::set<std::string> held_shm_files(pid_t pid);
/// A data-sharing pool's writer process id, low 16 bits (its GUID prefix bytes 4-5); -1 if
/// `name` is no pool's.
int pool_writer_pid16(const std::string& name);
/// Whether this process can read every other's /proc/<pid>/fd and maps (root): other users'
/// are closed to anyone else.
bool sees_every_process();
/// Removes the port files of DDS `domain` (domain_port_files) that no live process holds, at two
/// looks kShmSettleMs apart, and nothing else (remove_unused_shm_files with every file as old and
/// no process). Returns the count.
int remove_unused_port_files(int domain);

/// The shared-memory ports process `pid` owns now: those whose exclusive lock
/// (`fastrtps_port<P>_el`) it holds open. Empty if it is gone.
std::set<long> ports_owned_by(pid_t pid);
/// Removes the files of `ports` (fastrtps_port<P>, its locks, its mutex) that no live process
/// holds, at two looks kShmSettleMs apart, and nothing else. Returns the count. For a process that
/// shares its domain with others it did not start (a discovery server on domain 0): its own ports
/// are known, and another's mutex, held by nobody between port openings, is never taken.
int remove_unused_ports(const std::set<long>& ports);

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

/// Holds domain `domain` as a lease does (a flock on its lock file, until this process exits), if
/// no other process holds it; false if one does or the folder cannot be used.
bool hold_domain(int32_t domain);
/// The DDS domain of a distributed run that this process launches: `flag` (--domain) if >= 0, as
/// is (the caller holds it, or knows why not); else `configured` (bus.domain) if not 0 and free
/// on this machine, then held (a run's saved config.toml names the domain it ran on, and
/// rerunning it takes the same one if it can); else a leased one (lease_domain), with a warning
/// on stderr if `configured` was held by another process.
int32_t run_domain(int64_t flag, int32_t configured);

/// A domain leased as lease_domain() does, but given back when this object goes: for a process
/// that runs many experiments one after another (`pursuit bench`, a local sweep), which would
/// otherwise hold a domain per run until it exits and run out of them.
class DomainLease {
 public:
  /// Leases a domain, waiting at most 10 s; falls back to a random id with a warning on stderr,
  /// as lease_domain() does.
  DomainLease();
  /// Domain `domain` held the same way, if no other process holds it; std::nullopt if one does or
  /// the folder cannot be used.
  static std::optional<DomainLease> hold(int32_t domain);
  ~DomainLease();
  DomainLease(DomainLease&& other) noexcept;
  DomainLease& operator=(DomainLease&& other) noexcept;
  DomainLease(const DomainLease&) = delete;
  DomainLease& operator=(const DomainLease&) = delete;

  int32_t domain() const { return domain_; }
  /// Whether the domain is held (false: the random fallback).
  bool held() const { return fd_ >= 0; }

 private:
  DomainLease(int32_t domain, int fd) : domain_(domain), fd_(fd) {}

  int32_t domain_ = 0;
  int fd_ = -1;  // the lock file, flocked; closing it gives the domain back
};
/// A run's or a sweep's hold on its folder: an exclusive flock on dir/.pursuit.lock, which holds the
/// holder's pid, so that two runs or two sweeps never write into one folder at once. Given back
/// when this object goes, or by the kernel when the process ends, however it ends.
class FolderHold {
 public:
  /// Holds `dir` (made if missing). Throws std::runtime_error, one line naming the folder and the
  /// process that holds it, if another does. On a file system without locks (some network
  /// mounts) it holds nothing and refuses nothing.
  explicit FolderHold(const std::string& dir);

 private:
  bus::FileLock lock_;
};
/// Installs `stop` for SIGHUP: a closed terminal or ssh session stops a run as Ctrl-C does, unless
/// the user asked for it to outlive the session (nohup: SIGHUP ignored, and left so).
void stop_on_hangup(const struct sigaction& stop);
/// The arguments process `pid` was started with (argv[0] first), from /proc; empty if it is gone,
/// a zombie, or not readable.
std::vector<std::string> process_arguments(pid_t pid);
/// The first live process on this host whose arguments `matches` accepts; -1 if there is none.
pid_t find_process(const std::function<bool(const std::vector<std::string>&)>& matches);
/// The first live process on this host whose argv[0] is `program` and whose arguments hold `flag`
/// followed by `value`; -1 if there is none.
pid_t find_process(const std::string& program, const std::string& flag, const std::string& value);
/// Whether process `pid` is still the one find_process(program, flag, value) found (a pid can be
/// reused once its process is gone).
bool is_process(pid_t pid, const std::string& program, const std::string& flag, const std::string& value);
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
