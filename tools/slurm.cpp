#include "tools/slurm.hpp"

#include <unistd.h>

#include <cctype>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

#include "tools/launcher.hpp"
#include "tools/sweep.hpp"

namespace pursuit::tools {
namespace {

// #SBATCH lines are not shell words: a value there cannot be quoted, so it must not need quoting.
bool plain_value(const std::string& s) {
  for (char c : s) {
    if (std::isspace(static_cast<unsigned char>(c)) || c == '"' || c == '\'' || c == '\\' || c == '#') return false;
  }
  return true;
}

void sbatch_line(std::ostringstream& s, const std::string& flag, const std::string& value) {
  if (!value.empty()) s << "#SBATCH --" << flag << "=" << value << "\n";
}

void site_lines(std::ostringstream& s, const SlurmOptions& o, bool with_cpus) {
  sbatch_line(s, "partition", o.partition);
  sbatch_line(s, "account", o.account);
  sbatch_line(s, "time", o.time);
  if (with_cpus && o.cpus_per_task > 0) sbatch_line(s, "cpus-per-task", std::to_string(o.cpus_per_task));
}

}  // namespace

std::string check_slurm_options(const SlurmOptions& o) {
  if (!plain_value(o.partition)) return "--partition " + o.partition + ": must be one word (a partition name)";
  if (!plain_value(o.account)) return "--account " + o.account + ": must be one word (an account name)";
  if (!o.time.empty()) {
    // Slurm's forms: M, M:S, H:M:S, D-H, D-H:M, D-H:M:S (digits, ':' and one '-').
    bool ok = std::isdigit(static_cast<unsigned char>(o.time.front())) &&
              std::isdigit(static_cast<unsigned char>(o.time.back()));
    int dashes = 0, colons = 0;
    for (char c : o.time) {
      if (c == '-') ++dashes;
      else if (c == ':') ++colons;
      else if (!std::isdigit(static_cast<unsigned char>(c))) ok = false;
    }
    if (!ok || dashes > 1 || colons > 2) {
      return "--time " + o.time + ": expected Slurm's MINUTES, H:M:S or D-H:M:S";
    }
  }
  return "";
}

std::string array_spec(const std::vector<std::size_t>& tasks, unsigned throttle) {
  std::string out;
  for (std::size_t i = 0; i < tasks.size();) {
    std::size_t j = i;
    while (j + 1 < tasks.size() && tasks[j + 1] == tasks[j] + 1) ++j;
    if (!out.empty()) out += ',';
    out += std::to_string(tasks[i]);
    if (j > i) out += "-" + std::to_string(tasks[j]);
    i = j + 1;
  }
  if (throttle > 0) out += "%" + std::to_string(throttle);
  return out;
}

std::string sweep_array_script(const SlurmOptions& o, const std::string& out_dir, const std::string& job_name,
                               const std::string& array) {
  std::ostringstream s;
  s << "#!/bin/bash\n"
    << "# Slurm job " << job_name << ": one array task per line of commands.txt (pursuit sweep).\n"
    << "#SBATCH --job-name=" << job_name << "\n"
    << "#SBATCH --array=" << array << "\n"
    << "#SBATCH --ntasks=1\n"
    << "#SBATCH --output=" << out_dir << "/slurm/%A_%a.out\n"
    << "#SBATCH --requeue\n";
  site_lines(s, o, true);
  s << "#\n"
    << "# Task i runs line i of commands.txt exactly, the line the local backend runs; its output goes\n"
    << "# to the run's log (plan.tsv), its exit code to exit/i for `pursuit sweep --collect`.\n"
    << "# A distributed run leases a DDS domain that no other run on the node holds, so tasks that\n"
    << "# share a node never meet; an in-process run needs none.\n"
    << "set -u\n"
    << "out=" << shell_line({out_dir}) << "\n"
    << "i=${SLURM_ARRAY_TASK_ID:?not a Slurm array task}\n"
    << "line=$(sed -n \"${i}p\" \"$out/commands.txt\")\n"
    << "log=$(awk -F '\\t' -v i=\"$i\" '$1 == i { print $6 }' \"$out/plan.tsv\")\n"
    << "if [ -z \"$line\" ] || [ -z \"$log\" ]; then\n"
    << "  echo \"pursuit sweep: task $i: no line $i in $out/commands.txt or $out/plan.tsv\" >&2\n"
    << "  exit 2\n"
    << "fi\n"
    << "mkdir -p \"$out/exit\"\n"
    << "rm -f \"$out/exit/$i\"\n"
    << "echo \"task $i on $(hostname): $line\" >&2\n"
    << "eval \"$line\" >> \"$log\" 2>&1\n"
    << "rc=$?\n"
    << "echo \"$rc\" > \"$out/exit/$i\"\n"
    << "exit \"$rc\"\n";
  return s.str();
}

std::string sweep_collect_script(const SlurmOptions& o, const std::string& out_dir, const std::string& job_name,
                                 const std::string& pursuit_exe) {
  std::ostringstream s;
  s << "#!/bin/bash\n"
    << "# Slurm job " << job_name << "-collect: runs.csv, aggregate.csv, curves.csv and the plots from the\n"
    << "# array's runs that finished (submitted with --dependency=afterany on the array job).\n"
    << "#SBATCH --job-name=" << job_name << "-collect\n"
    << "#SBATCH --ntasks=1\n"
    << "#SBATCH --output=" << out_dir << "/slurm/collect-%j.out\n";
  SlurmOptions site = o;
  site.cpus_per_task = 0;
  site_lines(s, site, false);
  s << "exec " << shell_line({pursuit_exe, "sweep", "--collect", out_dir}) << "\n";
  return s.str();
}

std::string slurm_run_script(const SlurmOptions& o, const std::string& out_dir, const std::string& job_name,
                             int ntasks, const std::string& run_line) {
  std::ostringstream s;
  s << "#!/bin/bash\n"
    << "# pursuit slurm-run: one distributed experiment as one job. The batch step (first node) starts\n"
    << "# a Fast DDS discovery server and the world there, the escapee and chasers as the other tasks.\n"
    << "#SBATCH --job-name=" << job_name << "\n"
    << "#SBATCH --ntasks=" << ntasks << "\n"
    << "#SBATCH --output=" << out_dir << "/slurm-%j.out\n";
  site_lines(s, o, true);
  s << "exec " << run_line << "\n";
  return s.str();
}

std::string multi_prog_file(const std::vector<SlurmTask>& tasks) {
  std::string out = "# srun --multi-prog: task number, then its command line\n";
  for (const SlurmTask& t : tasks) out += std::to_string(t.task) + " " + shell_line(t.argv) + "\n";
  return out;
}

std::string parse_job_id(const std::string& sbatch_output) {
  std::istringstream in(sbatch_output);
  std::string line;
  while (std::getline(in, line)) {
    std::string id;
    for (char c : line) {
      if (!std::isdigit(static_cast<unsigned char>(c))) break;
      id += c;
    }
    const std::size_t rest = id.size();
    if (!id.empty() && (rest == line.size() || line[rest] == ';' || line[rest] == '\r')) return id;
  }
  return "";
}

std::string find_on_path(const std::string& program) {
  if (program.find('/') != std::string::npos) return access(program.c_str(), X_OK) == 0 ? program : "";
  const char* path = std::getenv("PATH");
  std::istringstream dirs(path ? path : "/usr/bin:/bin");
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    if (dir.empty()) dir = ".";
    const std::string candidate = dir + "/" + program;
    if (access(candidate.c_str(), X_OK) == 0) return candidate;
  }
  return "";
}

std::string submit_sbatch(const std::vector<std::string>& args) {
  const std::string sbatch = find_on_path("sbatch");
  if (sbatch.empty()) {
    throw std::runtime_error("sbatch: not found on PATH (Slurm's client commands are needed to submit; "
                             "--dry-run prints the script instead)");
  }
  std::vector<std::string> argv{sbatch, "--parsable"};
  argv.insert(argv.end(), args.begin(), args.end());
  std::string output;
  // sbatch only queues the job: a minute is far more than it takes, even on a busy controller.
  const int status = run_program_output(argv, std::chrono::seconds(60), &output);
  const std::string id = parse_job_id(output);
  if (status != 0 || id.empty()) {
    std::string first = output.substr(0, output.find('\n'));
    if (first.empty()) first = "no job id in its output";
    throw std::runtime_error("sbatch failed: " + first);
  }
  return id;
}

}  // namespace pursuit::tools
