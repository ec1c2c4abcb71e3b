// pursuit security init DIR: the DDS-Security folder of secured runs (docs/dds.md, "DDS-Security").

#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

#include "bus/messages.hpp"
#include "tools/commands.hpp"
#include "tools/security_init.hpp"

namespace pursuit::tools {
namespace {

struct SecurityInitOptions {
  std::string dir;
  int robots = 3;
  int days = 365;
};

int run_security_init(const SecurityInitOptions& o) {
  security_init(o.dir, o.robots, o.days);
  std::printf("security folder %s: CA, governance, and world, escapee, chaser1..%d and tool identities\n"
              "copy ca.pem, governance.p7s and each machine's permissions/<name>.p7s and identities/<name>.{pem,key};\n"
              "keep %s/ca (the CA key) here. Then: pursuit run --security %s\n",
              o.dir.c_str(), o.robots, o.dir.c_str(), o.dir.c_str());
  return EXIT_SUCCESS;
}

}  // namespace

Command add_security_command(CLI::App& sub) {
  sub.require_subcommand(1);
  auto o = std::make_shared<SecurityInitOptions>();
  CLI::App* init = sub.add_subcommand("init", "make a CA, governance, and a certificate, key and permissions per robot");
  init->add_option("DIR", o->dir, "the folder to make (refused if it holds a ca.pem)")->required();
  init->add_option("--robots", o->robots, "chasers the permissions cover (chaser1..N)")
      ->check(CLI::Range(1, bus::kMaxChasers));
  init->add_option("--days", o->days, "validity of certificates and permissions, days")->check(CLI::Range(1, 36500));
  return [o] { return run_security_init(*o); };
}

}  // namespace pursuit::tools
