// pursuit shm-clean: removes the Fast DDS files in /dev/shm that processes gone from this host left
// (docs/dds.md, "Shared memory hygiene"). `pursuit run` cleans up after its own processes; a robot
// program started by hand and killed, or a crashed tool, leaves about 20 files (several MB) that
// nothing else removes until the machine restarts.

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

#include "tools/commands.hpp"
#include "tools/launcher.hpp"

namespace pursuit::tools {
namespace {

struct ShmCleanOptions {
  bool dry_run = false;
  bool quiet = false;
};

int run_shm_clean(const ShmCleanOptions& o) {
  const auto files = remove_stale_shm_files(o.dry_run);
  std::uintmax_t bytes = 0;
  for (const auto& [name, size] : files) {
    bytes += size;
    if (!o.quiet) std::printf("%s /dev/shm/%s (%ju bytes)\n", o.dry_run ? "would remove" : "removed", name.c_str(), size);
  }
  std::printf("%s %zu file(s), %.1f MiB, of Fast DDS processes gone from this host%s\n",
              o.dry_run ? "would remove" : "removed", files.size(), static_cast<double>(bytes) / (1024.0 * 1024.0),
              sees_every_process() ? "" : " (not root: port files left alone, other users' processes are not seen)");
  return EXIT_SUCCESS;
}

}  // namespace

Command add_shm_clean_command(CLI::App& sub) {
  auto o = std::make_shared<ShmCleanOptions>();
  sub.footer(
      "Takes a transport segment nobody holds, a data-sharing pool nobody holds whose writer is alive\n"
      "nowhere on this host, and the port files of a DDS domain no live process of this host is on;\n"
      "each only if so at two looks 250 ms apart. Runs beside live experiments without touching them.\n"
      "Judges by the processes it can see: run it on the host, not in a container sharing its /dev/shm;\n"
      "as a user other than root it leaves port files alone (other users' processes are not seen).");
  sub.add_flag("--dry-run", o->dry_run, "say what would be removed, remove nothing");
  sub.add_flag("-q,--quiet", o->quiet, "only the total");
  return [o] { return run_shm_clean(*o); };
}

}  // namespace pursuit::tools
