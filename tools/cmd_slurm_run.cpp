// pursuit slurm-run [run flags]: one distributed experiment as one Slurm job. Outside a job it
// freezes the effective config into the run folder, writes the batch script (chasers + 2 tasks)
// and submits it; inside a job (SLURM_JOB_ID set: the batch script, or salloc) it runs the
// experiment there: a discovery server and the world on this, the first, node, the escapee and the
// chasers as the job's other tasks (tools/experiment.cpp, run_slurm_job).

#include <arpa/inet.h>
#include <ifaddrs.h>
#include <net/if.h>
#include <netdb.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include "tools/commands.hpp"
#include "tools/experiment.hpp"
#include "tools/launcher.hpp"
#include "tools/run_flags.hpp"
#include "tools/slurm.hpp"
#include "tools/sweep.hpp"

namespace pursuit::tools {
namespace {
namespace fs = std::filesystem;

struct SlurmRunFlags {
  RunFlags run;
  SlurmOptions slurm;
  std::vector<CLI::Option*> slurm_flags;  // only when submitting
  bool dry_run = false;
  std::string server_ip;
  int server_port = 0;
};

bool loopback(const std::string& ip) { return ip.rfind("127.", 0) == 0; }

// This node's address as other nodes reach it: the host name's IPv4 address (what Slurm's
// NodeAddr usually is), else the first up, non-loopback IPv4 interface.
std::string this_node_ip() {
  char host[256] = {};
  if (gethostname(host, sizeof host - 1) == 0) {
    addrinfo hints{};
    hints.ai_family = AF_INET;
    addrinfo* res = nullptr;
    if (getaddrinfo(host, nullptr, &hints, &res) == 0) {
      std::string found;
      for (addrinfo* a = res; a && found.empty(); a = a->ai_next) {
        char buf[INET_ADDRSTRLEN];
        const auto* sin = reinterpret_cast<const sockaddr_in*>(a->ai_addr);
        if (inet_ntop(AF_INET, &sin->sin_addr, buf, sizeof buf) && !loopback(buf)) found = buf;
      }
      freeaddrinfo(res);
      if (!found.empty()) return found;
    }
  }
  ifaddrs* ifs = nullptr;
  std::string found;
  if (getifaddrs(&ifs) == 0) {
    for (ifaddrs* i = ifs; i && found.empty(); i = i->ifa_next) {
      if (!i->ifa_addr || i->ifa_addr->sa_family != AF_INET || !(i->ifa_flags & IFF_UP)) continue;
      char buf[INET_ADDRSTRLEN];
      const auto* sin = reinterpret_cast<const sockaddr_in*>(i->ifa_addr);
      if (inet_ntop(AF_INET, &sin->sin_addr, buf, sizeof buf) && !loopback(buf)) found = buf;
    }
    freeifaddrs(ifs);
  }
  return found.empty() ? "127.0.0.1" : found;
}

ExperimentConfig checked_config(const SlurmRunFlags& f) {
  if (!f.run.mode.empty() && f.run.mode != "distributed") {
    throw ConfigError("--mode " + f.run.mode + ": pursuit slurm-run runs the distributed mode (for in-process "
                      "runs on Slurm use pursuit sweep --backend slurm)");
  }
  if (f.run.view && f.run.view->count() > 0) {
    throw ConfigError("--view: not with pursuit slurm-run (watch the job with pursuit view --domain D "
                      "and the job's discovery server, see docs/cluster.md)");
  }
  ExperimentConfig config = run_flags_config(f.run);
  config.launch.mode = "distributed";
  if (config.bus.transport == "shm") {
    throw ConfigError("bus.transport = shm: the tasks of a Slurm job may be on other nodes; use default or udp");
  }
  return config;
}

// Inside the job: the experiment itself.
int run_in_job(const SlurmRunFlags& f) {
  ExperimentConfig config = checked_config(f);
  // No other run on this node holds it (its ports are ours).
  config.bus.domain = run_domain(f.run.domain >= 0 ? std::min<int64_t>(f.run.domain, 232) : -1, config.bus.domain);
  const std::string ip = f.server_ip.empty() ? this_node_ip() : f.server_ip;
  // One port per leased domain, so two jobs' servers on one node never collide.
  const int port = f.server_port > 0 ? f.server_port : 11811 + config.bus.domain;
  config.bus.discovery = "server";
  config.bus.server = ip + ":" + std::to_string(port);
  const std::string problem = config.bus.check();
  if (!problem.empty()) throw ConfigError(problem);
  const RunOptions options = run_flags_options(f.run, config);
  SlurmJobOptions job;
  job.server = config.bus.server;
  const char* ntasks = std::getenv("SLURM_NTASKS");
  job.tasks = ntasks ? std::atoi(ntasks) : 0;
  return run_slurm_job(config, options, job).exit_code;
}

// Outside a job: freeze the experiment into its folder and submit it.
int submit(const SlurmRunFlags& f) {
  const std::string problem = check_slurm_options(f.slurm);
  if (!problem.empty()) throw ConfigError(problem);
  ExperimentConfig config = checked_config(f);
  // The job may start in another folder: the Q-tables' folder is fixed now.
  config.launch.qtable_dir = fs::absolute(config.launch.qtable_dir).lexically_normal().string();
  const RunOptions options = run_flags_options(f.run, config);
  const std::string out = fs::absolute(options.out_dir).lexically_normal().string();
  for (char c : out) {
    if (c == ' ' || c == '\t') throw ConfigError("--out " + out + ": Slurm's #SBATCH lines cannot hold a path with spaces");
  }
  const int ntasks = config.world.chasers + 2;
  const std::string frozen = out + "/slurm-run.toml";
  std::vector<std::string> line{executable_dir() + "/pursuit", "slurm-run", "--config", frozen, "--out", out};
  if (f.run.no_plot) line.push_back("--no-plot");
  line.push_back("--no-progress");
  line.insert(line.end(), {"--record", f.run.record});
  if (f.run.domain >= 0) line.insert(line.end(), {"--domain", std::to_string(f.run.domain)});
  if (!f.server_ip.empty()) line.insert(line.end(), {"--server-ip", f.server_ip});
  if (f.server_port > 0) line.insert(line.end(), {"--server-port", std::to_string(f.server_port)});
  const std::string script =
      slurm_run_script(f.slurm, out, "pursuit-run-" + std::to_string(config.run.seed), ntasks, shell_line(line));
  const std::string script_path = out + "/slurm-run.sbatch";
  if (f.dry_run) {
    std::printf("# %s\n%s", script_path.c_str(), script.c_str());
    return 0;
  }
  if (find_on_path("sbatch").empty()) {
    throw ConfigError("sbatch: not found on PATH (pursuit slurm-run submits with Slurm's sbatch; load the "
                      "site's Slurm module, or --dry-run to print the script)");
  }
  fs::create_directories(out);
  {
    std::ofstream cfg(frozen, std::ios::trunc);
    cfg << to_toml(config);
    std::ofstream sh(script_path, std::ios::trunc);
    sh << script;
    if (!cfg.flush() || !sh.flush()) throw ConfigError(out + ": cannot write the job's files");
  }
  const std::string job = submit_sbatch({script_path});
  std::printf("pursuit slurm-run: job %s (%d tasks: world, escapee, %d chasers) into %s\n", job.c_str(), ntasks,
              config.world.chasers, out.c_str());
  std::printf("  follow it:  squeue -j %s   and   tail -f %s/slurm-%s.out\n", job.c_str(), out.c_str(), job.c_str());
  std::fflush(stdout);
  return 0;
}

int slurm_run(const SlurmRunFlags& f) {
  const char* job = std::getenv("SLURM_JOB_ID");
  if (job && *job && !f.dry_run) {
    for (const CLI::Option* o : f.slurm_flags) {
      if (o->count() > 0) {
        throw ConfigError(o->get_name() + ": this is already inside Slurm job " + std::string(job) +
                          " (SLURM_JOB_ID); its resources were set when it was submitted");
      }
    }
    return run_in_job(f);
  }
  return submit(f);
}

}  // namespace

Command add_slurm_run_command(CLI::App& sub) {
  auto f = std::make_shared<SlurmRunFlags>();
  add_run_flags(sub, f->run);
  f->slurm_flags.push_back(sub.add_option("--partition", f->slurm.partition, "Slurm partition (default: the site's)"));
  f->slurm_flags.push_back(sub.add_option("--account", f->slurm.account, "Slurm account (default: the user's)"));
  f->slurm_flags.push_back(sub.add_option("--time", f->slurm.time, "Slurm time limit of the job (e.g. 2:00:00)"));
  f->slurm_flags.push_back(
      sub.add_option("--cpus-per-task", f->slurm.cpus_per_task, "Slurm CPUs per process")->check(CLI::PositiveNumber));
  sub.add_flag("--dry-run", f->dry_run, "print the batch script, submit nothing");
  sub.add_option("--server-ip", f->server_ip,
                 "address of the discovery server on the first node (default: its host name's IPv4 address)");
  sub.add_option("--server-port", f->server_port, "UDP port of the discovery server (default: 11811 + domain)")
      ->check(CLI::Range(1, 65535));
  sub.footer(
      "Outside a Slurm job: writes OUT/slurm-run.toml (the effective config) and OUT/slurm-run.sbatch "
      "(--ntasks = chasers + 2) and submits it. Inside one (SLURM_JOB_ID set): starts a Fast DDS discovery "
      "server and the world on this node and the escapee and chasers as the job's other tasks (srun "
      "--multi-prog); rounds.csv equals pursuit run --mode inprocess with the same config and seed. "
      "See docs/cluster.md.");
  return [f] { return slurm_run(*f); };
}

}  // namespace pursuit::tools
