#include "tools/launcher.hpp"

#include <dirent.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <mutex>
#include <random>
#include <stdexcept>
#include <thread>
#include <vector>

#include "bus/dds/dds_options.hpp"

namespace pursuit::tools {
namespace {

bool is_fastdds_file(const std::string& name) {
  return name.rfind("fastrtps_", 0) == 0 || name.rfind("sem.fastrtps_", 0) == 0 ||
         name.rfind("fast_datasharing_", 0) == 0;
}

bool starts_with(const std::string& s, const std::string& prefix) { return s.rfind(prefix, 0) == 0; }

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// What a Fast DDS file in /dev/shm is, from its name (Fast DDS 2.9.1, SharedMemGlobal.hpp,
// SharedMemManager.hpp, DataSharingPayloadPool.hpp, GuidUtils.hpp).
struct ShmName {
  enum class Kind { kOther, kPort, kSegment, kDataSharing };
  Kind kind = Kind::kOther;
  long port = -1;       // kPort: fastrtps_port<P>, fastrtps_port<P>_el / _sl, sem.fastrtps_port<P>_mutex
  std::string segment;  // kSegment: "fastrtps_<id>", the segment's own name (its lock adds "_el")
  int pid16 = -1;       // kDataSharing: the writer's process id, low 16 bits
};

ShmName parse_shm_name(const std::string& name) {
  ShmName n;
  std::string rest;
  if (starts_with(name, "sem.fastrtps_port") && ends_with(name, "_mutex")) {
    rest = name.substr(17, name.size() - 17 - 6);
  } else if (starts_with(name, "fastrtps_port")) {
    rest = name.substr(13);
    if (ends_with(rest, "_el") || ends_with(rest, "_sl")) rest.resize(rest.size() - 3);
  }
  if (!rest.empty()) {
    if (rest.size() <= 6 && rest.find_first_not_of("0123456789") == std::string::npos) {
      n.kind = ShmName::Kind::kPort;
      n.port = std::strtol(rest.c_str(), nullptr, 10);
    }
    return n;
  }
  if (starts_with(name, "fastrtps_")) {
    // A segment's id is 16 hex digits (SharedMemSegment::Id::to_string).
    std::string id = name.substr(9);
    if (ends_with(id, "_el")) id.resize(id.size() - 3);
    if (id.size() == 16 && id.find_first_not_of("0123456789abcdef") == std::string::npos) {
      n.kind = ShmName::Kind::kSegment;
      n.segment = "fastrtps_" + id;
    }
    return n;
  }
  if (starts_with(name, "fast_datasharing_")) {
    // fast_datasharing_<12 bytes of GUID prefix, "01.0f.78.fd.39.5b...">_<entity id>
    unsigned bytes[6];
    if (std::sscanf(name.c_str() + 17, "%2x.%2x.%2x.%2x.%2x.%2x", &bytes[0], &bytes[1], &bytes[2], &bytes[3],
                    &bytes[4], &bytes[5]) == 6) {
      n.kind = ShmName::Kind::kDataSharing;
      n.pid16 = static_cast<int>(bytes[4] | (bytes[5] << 8));
    }
  }
  return n;
}

// Whether `n` is a port file of DDS `domain` (>= 0): one of the domain's ports (bus::first_port).
bool is_port_of_domain(const ShmName& n, int domain) {
  if (domain < 0 || n.kind != ShmName::Kind::kPort) return false;
  const long lo = bus::first_port(domain);
  return n.port >= lo && n.port < lo + static_cast<long>(bus::kPortsPerDomain);
}

// Whether `name` is held now: a segment also while its pair (the segment, its lock) is.
bool held(const std::string& name, const std::set<std::string>& in_use) {
  if (in_use.count(name)) return true;
  const ShmName n = parse_shm_name(name);
  return n.kind == ShmName::Kind::kSegment && (in_use.count(n.segment) || in_use.count(n.segment + "_el"));
}

}  // namespace

std::set<std::string> domain_port_files(int domain) {
  std::set<std::string> out;
  for (const std::string& name : fastdds_shm_files()) {
    if (is_port_of_domain(parse_shm_name(name), domain)) out.insert(name);
  }
  return out;
}

std::set<std::string> fastdds_shm_files() {
  std::set<std::string> out;
  if (DIR* d = opendir("/dev/shm")) {
    while (dirent* e = readdir(d)) {
      if (is_fastdds_file(e->d_name)) out.insert(e->d_name);
    }
    closedir(d);
  }
  return out;
}

namespace {

// The /dev/shm files (names without the folder) that process `pid` (a /proc entry) holds open.
std::vector<std::string> shm_descriptors(const std::string& pid) {
  std::vector<std::string> out;
  const std::string fd_dir = "/proc/" + pid + "/fd";
  DIR* fds = opendir(fd_dir.c_str());
  if (!fds) return out;
  while (dirent* f = readdir(fds)) {
    char target[PATH_MAX];
    const std::string link = fd_dir + "/" + f->d_name;
    const ssize_t n = readlink(link.c_str(), target, sizeof target - 1);
    if (n <= 0) continue;
    target[n] = '\0';
    if (std::strncmp(target, "/dev/shm/", 9) == 0) out.emplace_back(target + 9);
  }
  closedir(fds);
  return out;
}

// What held_shm_files(pid) says, of a /proc entry's name, into `out`.
void add_held_shm_files(const std::string& pid, std::set<std::string>& out) {
  // Open descriptors...
  for (std::string& f : shm_descriptors(pid)) out.insert(std::move(f));
  // ...and mappings (shared memory segments stay mapped after their descriptor is closed).
  std::ifstream maps("/proc/" + pid + "/maps");
  std::string line;
  while (std::getline(maps, line)) {
    const auto at = line.find("/dev/shm/");
    if (at == std::string::npos) continue;
    std::string name = line.substr(at + 9);
    const auto del = name.find(" (deleted)");
    if (del != std::string::npos) name.resize(del);
    out.insert(name);
  }
}

// Every process id /proc lists now.
std::vector<pid_t> live_pids() {
  std::vector<pid_t> out;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator("/proc", ec)) {
    const std::string name = e.path().filename().string();
    if (name.empty() || !std::all_of(name.begin(), name.end(), [](char c) { return c >= '0' && c <= '9'; })) continue;
    out.push_back(static_cast<pid_t>(std::stol(name)));
  }
  return out;
}

}  // namespace

std::set<std::string> held_shm_files(pid_t pid) {
  std::set<std::string> out;
  add_held_shm_files(std::to_string(pid), out);
  return out;
}

std::set<std::string> shm_files_in_use() {
  std::set<std::string> out;
  for (const pid_t pid : live_pids()) add_held_shm_files(std::to_string(pid), out);
  return out;
}

int pool_writer_pid16(const std::string& name) {
  const ShmName n = parse_shm_name(name);
  return n.kind == ShmName::Kind::kDataSharing ? n.pid16 : -1;
}

bool sees_every_process() { return ::geteuid() == 0; }

namespace {

std::mutex& lease_mutex() {
  static std::mutex mutex;  // std::random_device and the attempts, for threads of one process
  return mutex;
}

// The folder of the lock files, made if missing.
std::filesystem::path lock_dir() {
  namespace fs = std::filesystem;
  std::error_code ec;
  const char* env = std::getenv("PURSUIT_DOMAIN_LOCKS");
  const fs::path dir = env && *env ? fs::path(env) : fs::temp_directory_path(ec) / "pursuit-domains";
  fs::create_directories(dir, ec);
  fs::permissions(dir, fs::perms::all | fs::perms::sticky_bit, ec);  // shared by every user's runs
  return dir;
}

// Domain `domain`'s lock file, opened and flocked: its descriptor; -1 if it cannot be opened,
// -2 if another open file description holds it.
int lock_domain(const std::filesystem::path& dir, int32_t domain) {
  const std::string path = (dir / (std::to_string(domain) + ".lock")).string();
  // Read-only: flock needs no write access, so another user's lock file serves as well.
  const int fd = ::open(path.c_str(), O_RDONLY | O_CREAT | O_CLOEXEC, 0666);
  if (fd < 0) return -1;
  // Per open file description: a second lease of the same domain in this process fails too.
  if (::flock(fd, LOCK_EX | LOCK_NB) == 0) return fd;
  ::close(fd);
  return -2;
}

// The lease: a domain and its lock file's descriptor (flocked), or std::nullopt.
std::optional<std::pair<int32_t, int>> lease_with_fd(std::chrono::milliseconds timeout) {
  std::lock_guard<std::mutex> lock(lease_mutex());
  const std::filesystem::path dir = lock_dir();
  // Every domain once per pass, in a random order: random draws with repeats missed the one free
  // domain of 200 in 400 draws about one time in seven.
  std::vector<int32_t> order(200);
  for (int32_t d = 1; d <= 200; ++d) order[static_cast<std::size_t>(d - 1)] = d;
  std::random_device rd;
  std::mt19937 shuffle_rng(rd());
  const auto give_up = std::chrono::steady_clock::now() + timeout;
  bool opened_any = false;
  do {
    std::shuffle(order.begin(), order.end(), shuffle_rng);
    for (const int32_t domain : order) {
      const int fd = lock_domain(dir, domain);
      if (fd == -1) continue;
      opened_any = true;
      if (fd >= 0) return std::make_pair(domain, fd);
    }
    if (!opened_any) return std::nullopt;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));  // every domain held: poll again
  } while (std::chrono::steady_clock::now() < give_up);
  return std::nullopt;
}

int32_t random_domain_with_warning() {
  std::random_device rd;
  const int domain = 1 + static_cast<int>(rd() % 200);
  std::fprintf(stderr, "warning: no DDS domain lease (see $PURSUIT_DOMAIN_LOCKS); using random domain %d\n", domain);
  return domain;
}

}  // namespace

std::optional<int32_t> try_lease_domain(std::chrono::milliseconds timeout) {
  const auto lease = lease_with_fd(timeout);
  if (!lease) return std::nullopt;
  return lease->first;  // the descriptor is never closed: held until exit
}

int32_t lease_domain() {
  if (const std::optional<int32_t> d = try_lease_domain(std::chrono::seconds(10))) return *d;
  return random_domain_with_warning();
}

bool hold_domain(int32_t domain) {
  std::lock_guard<std::mutex> lock(lease_mutex());
  return lock_domain(lock_dir(), domain) >= 0;  // the descriptor is never closed: held until exit
}

int32_t run_domain(int64_t flag, int32_t configured) {
  if (flag >= 0) return static_cast<int32_t>(std::min<int64_t>(flag, 1000000));  // the config check bounds it
  if (configured == 0) return lease_domain();
  if (hold_domain(configured)) return configured;
  const int32_t leased = lease_domain();
  std::fprintf(stderr, "warning: bus.domain = %d is held by another run on this machine: using domain %d\n",
               configured, leased);
  return leased;
}

DomainLease::DomainLease() {
  if (const auto lease = lease_with_fd(std::chrono::seconds(10))) {
    domain_ = lease->first;
    fd_ = lease->second;
  } else {
    domain_ = random_domain_with_warning();
  }
}

std::optional<DomainLease> DomainLease::hold(int32_t domain) {
  std::lock_guard<std::mutex> lock(lease_mutex());
  const int fd = lock_domain(lock_dir(), domain);
  if (fd < 0) return std::nullopt;
  return DomainLease(domain, fd);
}

DomainLease::~DomainLease() {
  if (fd_ >= 0) ::close(fd_);
}

DomainLease::DomainLease(DomainLease&& other) noexcept : domain_(other.domain_), fd_(other.fd_) { other.fd_ = -1; }

DomainLease& DomainLease::operator=(DomainLease&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) ::close(fd_);
    domain_ = other.domain_;
    fd_ = other.fd_;
    other.fd_ = -1;
  }
  return *this;
}

void stop_on_hangup(const struct sigaction& stop) {
  struct sigaction now {};
  if (sigaction(SIGHUP, nullptr, &now) == 0 && now.sa_handler == SIG_IGN) return;
  sigaction(SIGHUP, &stop, nullptr);
}

FolderHold::FolderHold(const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(dir, ec);
  const std::string holder = lock_.take((fs::path(dir) / ".pursuit.lock").string());
  if (!holder.empty()) {
    throw std::runtime_error(dir + ": another run or sweep is writing into this folder (" + holder +
                             "); wait for it to end or pick another --out");
  }
}

std::string executable_dir() {
  char buf[PATH_MAX];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) return ".";
  buf[n] = '\0';
  std::string path(buf);
  return path.substr(0, path.rfind('/'));
}

std::string find_program(const std::string& name) {
  if (name.find('/') != std::string::npos) return access(name.c_str(), X_OK) == 0 ? name : "";
  const char* env = std::getenv("PATH");
  std::string dirs = env != nullptr ? env : "/usr/bin:/bin";
  dirs += ":/usr/sbin:/sbin";
  std::size_t at = 0;
  while (at <= dirs.size()) {
    const std::size_t colon = std::min(dirs.find(':', at), dirs.size());
    const std::string dir = dirs.substr(at, colon - at);
    at = colon + 1;
    if (dir.empty()) continue;
    const std::string path = dir + "/" + name;
    if (access(path.c_str(), X_OK) == 0) return path;
  }
  return "";
}

int run_program(const std::vector<std::string>& argv, const std::string& log_path, std::chrono::milliseconds timeout) {
  ProcessGroup group;
  group.spawn(argv.empty() ? "program" : argv[0], argv, log_path);
  if (!group.wait_all(timeout)) {
    group.stop_all(std::chrono::milliseconds(1000));
    return -1;
  }
  return group.child(0).exit_code;
}

int run_program_output(const std::vector<std::string>& argv, std::chrono::milliseconds timeout, std::string* output) {
  // A file, not a pipe: a program that writes more than a pipe holds cannot block on it.
  std::error_code ec;
  std::string path = (std::filesystem::temp_directory_path(ec) / "pursuit-output-XXXXXX").string();
  const int fd = ::mkstemp(path.data());
  if (fd < 0) throw std::runtime_error(path + ": cannot create a file for a program's output: " + std::strerror(errno));
  ::close(fd);
  int code = -1;
  try {
    code = run_program(argv, path, timeout);
  } catch (...) {
    ::unlink(path.c_str());
    throw;
  }
  std::ifstream in(path, std::ios::binary);
  output->assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  ::unlink(path.c_str());
  return code;
}

ProcessGroup::ProcessGroup() : shm_before_(fastdds_shm_files()) {}

ProcessGroup::~ProcessGroup() {
  poll();
  stop_all(std::chrono::milliseconds(2000));
}

std::size_t ProcessGroup::spawn(const std::string& name, const std::vector<std::string>& argv,
                                const std::string& log_path) {
  if (argv.empty()) throw std::invalid_argument("spawn " + name + ": empty command");
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const int log = open(log_path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (log < 0) throw std::runtime_error(log_path + ": cannot open log file: " + std::strerror(errno));
  const pid_t pid = fork();
  if (pid < 0) {
    close(log);
    throw std::runtime_error("spawn " + name + ": fork failed: " + std::strerror(errno));
  }
  if (pid == 0) {
    // Child: own stdio, no stdin, default signal handling, then exec.
    dup2(log, STDOUT_FILENO);
    dup2(log, STDERR_FILENO);
    const int null = open("/dev/null", O_RDONLY);
    if (null >= 0) dup2(null, STDIN_FILENO);
    signal(SIGINT, SIG_IGN);  // Ctrl-C goes to the launcher, which stops the children in order
    signal(SIGHUP, SIG_IGN);  // and so does a closed terminal
    prctl(PR_SET_PDEATHSIG, SIGTERM);  // and if the launcher dies, they stop too
    signal(SIGTERM, SIG_DFL);
    execv(args[0], args.data());
    const char* msg = "exec failed\n";
    (void)!write(STDERR_FILENO, msg, std::strlen(msg));
    _exit(127);
  }
  close(log);
  children_.push_back(Child{name, pid, true, -1});
  return children_.size() - 1;
}

bool ProcessGroup::poll() {
  bool any = false;
  for (Child& c : children_) {
    if (!c.running) continue;
    int status = 0;
    rusage usage{};
    const pid_t r = wait4(c.pid, &status, WNOHANG, &usage);
    if (r == c.pid) {
      c.running = false;
      c.max_rss_kb = usage.ru_maxrss;
      c.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    } else if (r < 0 && errno == ECHILD) {
      c.running = false;
    } else {
      any = true;
    }
  }
  return any;
}

bool ProcessGroup::wait_all(std::chrono::milliseconds timeout) {
  const auto until = std::chrono::steady_clock::now() + timeout;
  while (poll()) {
    if (std::chrono::steady_clock::now() >= until) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));  // polling a child's exit status
  }
  return true;
}

void ProcessGroup::stop_all(std::chrono::milliseconds grace) {
  if (!poll()) return;
  for (const Child& c : children_) {
    if (c.running) kill(c.pid, SIGTERM);
  }
  if (wait_all(grace)) return;
  for (const Child& c : children_) {
    if (c.running) kill(c.pid, SIGKILL);
  }
  wait_all(std::chrono::milliseconds(2000));
}

int ProcessGroup::clean_shm(int domain) { return remove_unused_shm_files(shm_before_, domain, pids()); }

std::vector<pid_t> ProcessGroup::pids() const {
  std::vector<pid_t> out;
  for (const Child& c : children_) out.push_back(c.pid);
  return out;
}

std::set<std::string> unused_shm_files(const std::set<std::string>& before, int domain, const std::vector<pid_t>& pids) {
  std::set<int> pid16;
  for (const pid_t p : pids) pid16.insert(static_cast<int>(p & 0xffff));
  const std::set<std::string> in_use = shm_files_in_use();
  std::set<std::string> unused;
  for (const std::string& f : fastdds_shm_files()) {
    if (held(f, in_use)) continue;
    const ShmName n = parse_shm_name(f);
    bool ours = false;
    switch (n.kind) {
      case ShmName::Kind::kPort: ours = is_port_of_domain(n, domain); break;
      case ShmName::Kind::kDataSharing: ours = !before.count(f) && pid16.count(n.pid16); break;
      case ShmName::Kind::kSegment: ours = !before.count(f); break;
      case ShmName::Kind::kOther: break;
    }
    if (ours) unused.insert(f);
  }
  return unused;
}

int remove_still_unused(const std::set<std::string>& candidates) {
  if (candidates.empty()) return 0;
  const std::set<std::string> in_use = shm_files_in_use();
  int removed = 0;
  for (const std::string& f : candidates) {
    if (held(f, in_use)) continue;
    if (unlink(("/dev/shm/" + f).c_str()) == 0) removed++;
  }
  return removed;
}

namespace {

// The second look of every removal, kShmSettleMs after the first: a starting process maps its new
// files within moments of making them.
int remove_after_second_look(const std::set<std::string>& candidates) {
  if (candidates.empty()) return 0;
  std::this_thread::sleep_for(std::chrono::milliseconds(kShmSettleMs));
  return remove_still_unused(candidates);
}

}  // namespace

int remove_unused_shm_files(const std::set<std::string>& before, int domain, const std::vector<pid_t>& pids) {
  return remove_after_second_look(unused_shm_files(before, domain, pids));
}

std::set<int> live_pid16s() {
  std::set<int> out;
  for (const pid_t pid : live_pids()) out.insert(static_cast<int>(pid & 0xffff));
  return out;
}

std::vector<std::string> process_arguments(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/cmdline", std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<std::string> args;
  std::size_t start = 0;
  while (start < text.size()) {
    const std::size_t end = std::min(text.find('\0', start), text.size());
    args.push_back(text.substr(start, end - start));
    start = end + 1;
  }
  return args;
}

namespace {

bool runs_with(const std::vector<std::string>& args, const std::string& program, const std::string& flag,
               const std::string& value) {
  if (args.empty() || args[0] != program) return false;
  for (std::size_t i = 1; i + 1 < args.size(); ++i) {
    if (args[i] == flag && args[i + 1] == value) return true;
  }
  return false;
}

}  // namespace

bool is_process(pid_t pid, const std::string& program, const std::string& flag, const std::string& value) {
  return runs_with(process_arguments(pid), program, flag, value);
}

pid_t find_process(const std::function<bool(const std::vector<std::string>&)>& matches) {
  for (const pid_t pid : live_pids()) {
    if (matches(process_arguments(pid))) return pid;
  }
  return -1;
}

pid_t find_process(const std::string& program, const std::string& flag, const std::string& value) {
  return find_process([&](const std::vector<std::string>& args) { return runs_with(args, program, flag, value); });
}

int remove_orphan_pools(const std::set<std::string>& before) {
  // The host sweep's rule for pools (stale_shm_files), on the pools made since `before`.
  std::set<std::string> orphans;
  for (const std::string& f : stale_shm_files(look_at_shm())) {
    if (!before.count(f) && parse_shm_name(f).kind == ShmName::Kind::kDataSharing) orphans.insert(f);
  }
  return remove_after_second_look(orphans);
}

ShmView look_at_shm() {
  ShmView v;
  v.files = fastdds_shm_files();
  v.in_use = shm_files_in_use();
  v.live_pid16 = live_pid16s();
  v.sees_all = sees_every_process();
  return v;
}

std::set<std::string> stale_shm_files(const ShmView& view) {
  // A domain is busy while any of its port files is held.
  const long base = static_cast<long>(bus::kPortBase);
  auto domain_of = [base](const ShmName& n) { return (n.port - base) / static_cast<long>(bus::kPortsPerDomain); };
  std::set<long> busy;
  for (const std::string& f : view.files) {
    const ShmName n = parse_shm_name(f);
    if (n.kind == ShmName::Kind::kPort && n.port >= base && held(f, view.in_use)) busy.insert(domain_of(n));
  }
  std::set<std::string> stale;
  for (const std::string& f : view.files) {
    if (held(f, view.in_use)) continue;
    const ShmName n = parse_shm_name(f);
    bool take = false;
    switch (n.kind) {
      case ShmName::Kind::kPort: take = view.sees_all && n.port >= base && !busy.count(domain_of(n)); break;
      case ShmName::Kind::kDataSharing: take = !view.live_pid16.count(n.pid16); break;
      case ShmName::Kind::kSegment: take = true; break;
      case ShmName::Kind::kOther: break;
    }
    if (take) stale.insert(f);
  }
  return stale;
}

std::string stale_shm_hint(const ShmView& view) {
  const std::size_t n = stale_shm_files(view).size();
  if (n == 0) return "";
  return "/dev/shm holds " + std::to_string(n) + " Fast DDS file(s) of processes gone from this host (killed or " +
         "crashed): `pursuit shm-clean` removes them (--dry-run to look first)";
}

std::vector<std::pair<std::string, std::uintmax_t>> remove_stale_shm_files(bool dry_run) {
  const std::set<std::string> first = stale_shm_files(look_at_shm());
  std::vector<std::pair<std::string, std::uintmax_t>> out;
  if (first.empty()) return out;
  std::this_thread::sleep_for(std::chrono::milliseconds(kShmSettleMs));
  // The second look judges each file again by the whole rule, not only by who holds it
  // (remove_after_second_look): a domain a participant joined meanwhile keeps its unheld mutexes.
  for (const std::string& f : stale_shm_files(look_at_shm())) {
    if (!first.count(f)) continue;
    const std::string path = "/dev/shm/" + f;
    std::error_code ec;
    const std::uintmax_t size = std::filesystem::file_size(path, ec);
    if (dry_run || unlink(path.c_str()) == 0) out.emplace_back(f, ec ? 0 : size);
  }
  return out;
}

int remove_unused_port_files(int domain) { return remove_unused_shm_files(fastdds_shm_files(), domain, {}); }

std::set<long> ports_owned_by(pid_t pid) {
  std::set<long> ports;
  for (const std::string& name : shm_descriptors(std::to_string(pid))) {
    if (!ends_with(name, "_el")) continue;
    const ShmName parsed = parse_shm_name(name);
    if (parsed.kind == ShmName::Kind::kPort) ports.insert(parsed.port);
  }
  return ports;
}

int remove_unused_ports(const std::set<long>& ports) {
  if (ports.empty()) return 0;
  const std::set<std::string> in_use = shm_files_in_use();
  std::set<std::string> candidates;
  for (const std::string& f : fastdds_shm_files()) {
    const ShmName n = parse_shm_name(f);
    if (n.kind == ShmName::Kind::kPort && ports.count(n.port) && !held(f, in_use)) candidates.insert(f);
  }
  return remove_after_second_look(candidates);
}

DomainShmSweep::~DomainShmSweep() {
  try {
    remove_unused_port_files(domain_);
  } catch (...) {
    // Leaving garbage behind is no reason to fail on the way out.
  }
}

}  // namespace pursuit::tools
