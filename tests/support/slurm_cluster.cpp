#include "tests/support/slurm_cluster.hpp"

#include <dirent.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <sstream>
#include <thread>

namespace pursuit::testing {
namespace fs = std::filesystem;
namespace {

bool on_path(const std::string& program) {
  const char* path = std::getenv("PATH");
  std::istringstream dirs(std::string(path ? path : "") + ":/usr/sbin:/sbin");
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    if (!dir.empty() && access((dir + "/" + program).c_str(), X_OK) == 0) return true;
  }
  return false;
}

std::string find_program(const std::string& program) {
  for (const char* dir : {"/usr/sbin", "/usr/bin", "/sbin", "/bin"}) {
    const std::string p = std::string(dir) + "/" + program;
    if (access(p.c_str(), X_OK) == 0) return p;
  }
  return program;
}

// A TCP port nothing listens on now (the kernel's pick for port 0).
int free_port() {
  const int s = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t len = sizeof a;
  int port = 0;
  if (bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0 &&
      getsockname(s, reinterpret_cast<sockaddr*>(&a), &len) == 0) {
    port = ntohs(a.sin_port);
  }
  close(s);
  return port;
}

std::string short_hostname() {
  char host[256] = {};
  gethostname(host, sizeof host - 1);
  std::string h(host);
  return h.substr(0, h.find('.'));
}

bool wait_exit(pid_t pid, std::chrono::milliseconds bound) {
  const auto until = std::chrono::steady_clock::now() + bound;
  while (std::chrono::steady_clock::now() < until) {
    int status = 0;
    const pid_t r = waitpid(pid, &status, WNOHANG);
    if (r == pid || (r < 0 && errno == ECHILD)) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));  // polling a child's exit
  }
  return false;
}

std::string tail_of(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string s = ss.str();
  return s.size() > 3000 ? s.substr(s.size() - 3000) : s;
}

}  // namespace

std::set<pid_t> slurmstepd_pids_of(const fs::path& dir) {
  std::set<pid_t> out;
  const std::string prefix = fs::absolute(dir).string() + "/";
  if (DIR* d = opendir("/proc")) {
    while (dirent* e = readdir(d)) {
      if (e->d_name[0] < '0' || e->d_name[0] > '9') continue;
      const std::string proc = std::string("/proc/") + e->d_name;
      std::ifstream comm(proc + "/comm");
      std::string name;
      std::getline(comm, name);
      if (name != "slurmstepd") continue;
      // Ours if it has a file of our folder open (slurmstepd keeps the cluster's slurmd.log open):
      // other clusters' steps, such as a test beside this one, are left alone.
      bool ours = false;
      if (DIR* fds = opendir((proc + "/fd").c_str())) {
        while (dirent* f = readdir(fds)) {
          char target[4096];
          const ssize_t n = readlink((proc + "/fd/" + f->d_name).c_str(), target, sizeof target - 1);
          if (n <= 0) continue;
          target[n] = '\0';
          if (std::string(target).rfind(prefix, 0) == 0) ours = true;
        }
        closedir(fds);
      }
      if (ours) out.insert(static_cast<pid_t>(std::atoi(e->d_name)));
    }
    closedir(d);
  }
  return out;
}

SlurmCluster::~SlurmCluster() {
  stop();
  if (!dir_.empty()) {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
}

std::string SlurmCluster::unavailable() {
  if (geteuid() != 0) return "needs root (slurmd and munged run as root here)";
  for (const char* p : {"munged", "slurmctld", "slurmd", "sbatch", "squeue", "srun"}) {
    if (!on_path(p)) {
      return std::string(p) + " not installed (Debian packages munge slurmctld slurmd slurm-client; tools/setup)";
    }
  }
  return "";
}

pid_t SlurmCluster::spawn(const std::vector<std::string>& argv, const fs::path& log) {
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const pid_t pid = fork();
  if (pid == 0) {
    const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    if (fd >= 0) {
      dup2(fd, STDOUT_FILENO);
      dup2(fd, STDERR_FILENO);
    }
    prctl(PR_SET_PDEATHSIG, SIGTERM);  // a crashed test takes its daemons with it
    execv(args[0], args.data());
    _exit(127);
  }
  if (pid > 0) daemons_.push_back(pid);
  return pid;
}

std::string SlurmCluster::start(const fs::path& dir, int cpus) {
  dir_ = dir;
  std::error_code ec;
  fs::create_directories(dir_ / "ctld", ec);
  fs::create_directories(dir_ / "d", ec);
  if (ec) return dir_.string() + ": " + ec.message();
  // Its own munge key: the machine's /etc/munge is left alone.
  {
    std::random_device rd;
    std::ofstream key(dir_ / "munge.key", std::ios::binary);
    for (int i = 0; i < 1024; ++i) key.put(static_cast<char>(rd() & 0xff));
  }
  fs::permissions(dir_ / "munge.key", fs::perms::owner_read, ec);
  const std::string host = short_hostname();
  const int ctld_port = free_port(), d_port = free_port();
  const std::string d = fs::absolute(dir_).string();
  conf_ = dir_ / "slurm.conf";
  {
    // Absolute paths everywhere: the daemons change directory, so relative ones break.
    std::ofstream c(conf_);
    c << "ClusterName=pursuit-test\n"
      << "SlurmctldHost=" << host << "(127.0.0.1)\n"
      << "SlurmctldPort=" << ctld_port << "\nSlurmdPort=" << d_port << "\n"
      << "SlurmUser=root\nSlurmdUser=root\n"
      << "AuthType=auth/munge\nCredType=cred/munge\nAuthInfo=socket=" << d << "/munge.sock\n"
      << "StateSaveLocation=" << d << "/ctld\nSlurmdSpoolDir=" << d << "/d\n"
      << "SlurmctldPidFile=" << d << "/slurmctld.pid\nSlurmdPidFile=" << d << "/slurmd.pid\n"
      << "SlurmctldLogFile=" << d << "/slurmctld.log\nSlurmdLogFile=" << d << "/slurmd.log\n"
      << "ProctrackType=proctrack/linuxproc\nTaskPlugin=task/none\n"
      << "SelectType=select/cons_tres\nSelectTypeParameters=CR_CPU\n"
      << "MpiDefault=none\nReturnToService=2\nSlurmdParameters=config_overrides\n"
      << "AccountingStorageType=accounting_storage/none\nJobCompType=jobcomp/none\n"
      << "SchedulerParameters=sched_interval=1\n"
      << "KillWait=30\n"  // SIGTERM, then SIGKILL 30 s later: a job that ends sooner ended by itself
      << "NodeName=" << host << " NodeAddr=127.0.0.1 CPUs=" << cpus << " State=UNKNOWN\n"
      << "PartitionName=test Nodes=" << host << " Default=YES MaxTime=INFINITE State=UP\n";
  }
  const fs::path sock = dir_ / "munge.sock";
  if (spawn({find_program("munged"), "-F", "-f", "--socket=" + sock.string(), "--key-file=" + d + "/munge.key",
             "--log-file=" + d + "/munged.log", "--pid-file=" + d + "/munged.pid", "--seed-file=" + d + "/munged.seed"},
            dir_ / "munged.out") <= 0) {
    return "cannot start munged";
  }
  // slurmctld needs munge's socket from the start: poll for it (bounded).
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (!fs::exists(sock) && std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));  // polling for the socket
  }
  if (!fs::exists(sock)) return "munged made no socket: " + tail_of(dir_ / "munged.out") + tail_of(dir_ / "munged.log");
  spawn({find_program("slurmctld"), "-D", "-i", "-f", conf_.string()}, dir_ / "slurmctld.out");
  spawn({find_program("slurmd"), "-D", "-f", conf_.string()}, dir_ / "slurmd.out");
  return "";
}

std::string SlurmCluster::run(const std::string& command, int* exit_code) const {
  const std::string cmd = "SLURM_CONF=" + conf_.string() + " " + command + " 2>/dev/null";
  std::string out;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return out;
  char buf[512];
  while (std::fgets(buf, sizeof buf, p)) out += buf;
  const int status = pclose(p);
  if (exit_code) *exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128;
  return out;
}

bool SlurmCluster::wait_idle(std::chrono::seconds bound) {
  const auto until = std::chrono::steady_clock::now() + bound;
  while (std::chrono::steady_clock::now() < until) {
    // The node shows unk (unknown) until slurmd registered, then idle.
    if (run("sinfo -h -o %t").find("idle") != std::string::npos) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(250));  // polling the node's state
  }
  return false;
}

bool SlurmCluster::wait_jobs_done(const std::vector<std::string>& jobs, std::chrono::seconds bound) {
  std::string list;
  for (const std::string& j : jobs) list += (list.empty() ? "" : ",") + j;
  const auto until = std::chrono::steady_clock::now() + bound;
  while (std::chrono::steady_clock::now() < until) {
    int rc = 0;
    const std::string q = run("squeue -h -o %i -j " + list, &rc);
    // squeue -j of jobs that left the queue prints nothing (or fails once they are purged).
    if (q.find_first_not_of(" \n") == std::string::npos) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(250));  // polling the queue
  }
  return false;
}

void SlurmCluster::stop() {
  if (daemons_.empty()) return;
  run("scancel --full --quiet --user=root");
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (run("squeue -h -o %i").find_first_not_of(" \n") != std::string::npos &&
         std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));  // polling the queue to drain
  }
  // Stop in reverse order of start: slurmd, slurmctld, munged.
  for (auto it = daemons_.rbegin(); it != daemons_.rend(); ++it) {
    kill(*it, SIGTERM);
    if (!wait_exit(*it, std::chrono::milliseconds(5000))) {
      kill(*it, SIGKILL);
      wait_exit(*it, std::chrono::milliseconds(2000));
    }
  }
  daemons_.clear();
  // Job steps of this cluster that outlived their slurmd (a test that failed midway).
  for (pid_t p : slurmstepd_pids_of(dir_)) kill(p, SIGKILL);
}

std::string SlurmCluster::logs() const {
  return "--- slurmctld.log\n" + tail_of(dir_ / "slurmctld.log") + "\n--- slurmd.log\n" + tail_of(dir_ / "slurmd.log");
}

}  // namespace pursuit::testing
