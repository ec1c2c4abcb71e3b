#include "tools/security_init.hpp"

#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "bus/dds/security_options.hpp"
#include "bus/messages.hpp"
#include "tools/launcher.hpp"

namespace pursuit::tools {
namespace {

namespace fs = std::filesystem;

// Every domain a run may use (DdsOptions::check: 0..232).
constexpr const char* kDomains = "<domains><id_range><min>0</min><max>232</max></id_range></domains>";

// The DDS partitions of experiments (DdsBus::set_experiment: "pursuit." + the experiment id).
constexpr const char* kExperimentPartitions = "<partitions><partition>pursuit.*</partition></partitions>";

std::string topics_xml(const std::vector<std::string>& topics) {
  std::string out = "<topics>";
  for (const std::string& t : topics) out += "<topic>" + t + "</topic>";
  return out + "</topics>";
}

// UTC xs:dateTime `offset` from now.
std::string utc_time(std::chrono::hours offset) {
  const std::time_t t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now() + offset);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &tm);
  return buf;
}

void write_text(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  if (!out.flush()) throw std::runtime_error(path.string() + ": cannot be written");
}

// The last line of a log, for an error message.
std::string last_line(const fs::path& log) {
  std::ifstream in(log);
  std::string line, last;
  while (std::getline(in, line)) {
    if (!line.empty()) last = line;
  }
  return last;
}

// openssl on PATH: the launcher execs a path, not a name.
std::string openssl_path() {
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path != nullptr ? path : "/usr/bin:/bin");
  std::string d;
  while (std::getline(dirs, d, ':')) {
    const fs::path candidate = fs::path(d.empty() ? "." : d) / "openssl";
    if (::access(candidate.c_str(), X_OK) == 0) return candidate.string();
  }
  throw std::runtime_error("security init: no openssl on PATH (sudo apt-get install openssl)");
}

// One openssl command, through the launcher's process spawning (no shell, no quoting); its
// output goes to `log`. Throws naming `step` and the log's last line if it fails.
void openssl(const std::string& step, std::vector<std::string> args, const fs::path& log) {
  args.insert(args.begin(), openssl_path());
  ProcessGroup group;
  group.spawn("openssl", args, log.string());
  if (!group.wait_all(std::chrono::seconds(60))) {
    throw std::runtime_error("security init: openssl (" + step + ") did not finish in 60 s; see " + log.string());
  }
  if (group.child(0).exit_code != 0) {
    throw std::runtime_error("security init: openssl (" + step + ") failed with code " +
                             std::to_string(group.child(0).exit_code) + ": " + last_line(log) + " (" +
                             log.string() + ")");
  }
}

}  // namespace

std::vector<std::string> security_identities(int chasers) {
  std::vector<std::string> out{"world", "escapee"};
  for (int k = 1; k <= chasers; ++k) out.push_back(bus::security_identity(k));
  out.push_back("tool");
  return out;
}

TopicGrant topic_grant(const std::string& identity, int chasers) {
  using bus::Topic;
  using bus::topic_name;
  TopicGrant g;
  std::vector<int32_t> robots{bus::kEscapeeId};
  for (int k = 1; k <= chasers; ++k) robots.push_back(k);
  if (identity == "world") {
    // Referee: the experiment, every observation, the truth and the results; it relays `save`.
    g.publish = {topic_name(Topic::kExperiment), topic_name(Topic::kState), topic_name(Topic::kRound),
                 topic_name(Topic::kControl)};
    for (int32_t id : robots) g.publish.push_back(topic_name(Topic::kObservation, id));
    g.subscribe = {topic_name(Topic::kStatus), topic_name(Topic::kControl)};
    for (int32_t id : robots) g.subscribe.push_back(topic_name(Topic::kAction, id));
  } else if (identity == "escapee") {
    g.publish = {topic_name(Topic::kAction, bus::kEscapeeId), topic_name(Topic::kStatus)};
    g.subscribe = {topic_name(Topic::kExperiment), topic_name(Topic::kObservation, bus::kEscapeeId),
                   topic_name(Topic::kRound), topic_name(Topic::kControl), topic_name(Topic::kHuman)};
  } else if (identity == "tool") {
    // ctl, human, view: they steer by control and human samples and watch what the world says.
    g.publish = {topic_name(Topic::kControl), topic_name(Topic::kHuman)};
    g.subscribe = {topic_name(Topic::kExperiment), topic_name(Topic::kState), topic_name(Topic::kRound),
                   topic_name(Topic::kStatus)};
  } else {
    for (int k = 1; k <= chasers; ++k) {
      if (identity != bus::security_identity(k)) continue;
      // A chaser writes only its own report and action (and its status), and reads its own
      // observation and its teammates' reports.
      g.publish = {topic_name(Topic::kReport, k), topic_name(Topic::kAction, k), topic_name(Topic::kStatus)};
      g.subscribe = {topic_name(Topic::kExperiment), topic_name(Topic::kObservation, k),
                     topic_name(Topic::kRound), topic_name(Topic::kControl)};
      for (int mate = 1; mate <= chasers; ++mate) {
        if (mate != k) g.subscribe.push_back(topic_name(Topic::kReport, mate));
      }
    }
  }
  return g;
}

std::string governance_xml() {
  std::ostringstream x;
  x << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
       "<!-- Pursuit governance (pursuit security init): who may join and how topics are protected. -->\n"
       "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\">\n"
       "  <domain_access_rules>\n"
       "    <domain_rule>\n"
       "      " << kDomains << "\n"
       "      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>\n"
       "      <enable_join_access_control>true</enable_join_access_control>\n"
       "      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>\n"
       "      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>\n"
       "      <rtps_protection_kind>NONE</rtps_protection_kind>\n"
       "      <topic_access_rules>\n"
       "        <topic_rule>\n"
       "          <topic_expression>pursuit/*</topic_expression>\n"
       "          <enable_discovery_protection>true</enable_discovery_protection>\n"
       "          <enable_liveliness_protection>true</enable_liveliness_protection>\n"
       "          <enable_read_access_control>true</enable_read_access_control>\n"
       "          <enable_write_access_control>true</enable_write_access_control>\n"
       "          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>\n"
       "          <data_protection_kind>ENCRYPT</data_protection_kind>\n"
       "        </topic_rule>\n"
       "      </topic_access_rules>\n"
       "    </domain_rule>\n"
       "  </domain_access_rules>\n"
       "</dds>\n";
  return x.str();
}

std::string permissions_xml(const std::string& identity, int chasers, const std::string& not_before,
                            const std::string& not_after) {
  const TopicGrant g = topic_grant(identity, chasers);
  std::ostringstream x;
  x << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
       "<!-- Pursuit permissions of " << identity << " (pursuit security init); everything else is denied. -->\n"
       "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\">\n"
       "  <permissions>\n"
       "    <grant name=\"" << identity << "\">\n"
       "      <subject_name>CN=" << identity << "</subject_name>\n"
       "      <validity><not_before>" << not_before << "</not_before><not_after>" << not_after
    << "</not_after></validity>\n"
       "      <allow_rule>\n"
       "        " << kDomains << "\n";
  // Each grant twice: in the default partition (pursuit/experiment lives there, seen by every
  // joiner) and in the experiments' partitions (pursuit.<experiment id>, every other topic). A rule
  // without <partitions> allows the default partition only.
  for (const char* partitions : {"", kExperimentPartitions}) {
    if (!g.publish.empty()) x << "        <publish>" << topics_xml(g.publish) << partitions << "</publish>\n";
    if (!g.subscribe.empty()) x << "        <subscribe>" << topics_xml(g.subscribe) << partitions << "</subscribe>\n";
  }
  x << "      </allow_rule>\n"
       "      <default>DENY</default>\n"
       "    </grant>\n"
       "  </permissions>\n"
       "</dds>\n";
  return x.str();
}

void security_init(const std::string& dir_text, int chasers, int days) {
  if (chasers < 1 || chasers > bus::kMaxChasers) {
    throw std::runtime_error("--robots " + std::to_string(chasers) + ": must be in [1, " +
                             std::to_string(bus::kMaxChasers) + "]");
  }
  if (days < 1) throw std::runtime_error("--days " + std::to_string(days) + ": must be 1 or more");
  const fs::path dir = fs::absolute(dir_text).lexically_normal();
  std::error_code ec;
  if (fs::exists(dir / "ca.pem", ec)) {
    throw std::runtime_error(dir.string() + ": already holds a security folder (ca.pem); pick another or remove it");
  }
  const fs::path secret = dir / "ca";  // the CA key: stays on this machine
  fs::create_directories(secret);
  fs::create_directories(dir / "permissions");
  fs::create_directories(dir / "identities");
  fs::permissions(secret, fs::perms::owner_all, fs::perm_options::replace);
  const fs::path log = secret / "openssl.log";
  const std::string d = std::to_string(days);
  const std::string ca_key = (secret / "ca.key").string();
  const std::string ca_pem = (dir / "ca.pem").string();
  const std::vector<std::string> ec_key{"genpkey", "-algorithm", "EC", "-pkeyopt", "ec_paramgen_curve:P-256", "-out"};
  auto key_args = [&](const std::string& out) {
    std::vector<std::string> a = ec_key;
    a.push_back(out);
    return a;
  };

  openssl("CA key", key_args(ca_key), log);
  openssl("CA certificate", {"req", "-new", "-x509", "-sha256", "-key", ca_key, "-subj", "/CN=Pursuit CA", "-days", d,
                             "-out", ca_pem},
          log);
  auto sign = [&](const std::string& step, const fs::path& xml, const fs::path& out) {
    openssl(step, {"smime", "-sign", "-text", "-in", xml.string(), "-out", out.string(), "-signer", ca_pem,
                   "-inkey", ca_key},
            log);
  };
  write_text(dir / "governance.xml", governance_xml());
  sign("sign governance", dir / "governance.xml", dir / "governance.p7s");

  // A day of slack before now, for clocks of other machines that run a little behind.
  const std::string not_before = utc_time(std::chrono::hours(-24));
  const std::string not_after = utc_time(std::chrono::hours(24 * days));
  int serial = 1;
  for (const std::string& id : security_identities(chasers)) {
    const bus::SecurityFiles f = bus::security_files(dir.string(), id);
    const std::string csr = (secret / (id + ".csr")).string();
    openssl(id + " key", key_args(f.private_key), log);
    fs::permissions(f.private_key, fs::perms::owner_read | fs::perms::owner_write, fs::perm_options::replace);
    openssl(id + " request", {"req", "-new", "-sha256", "-key", f.private_key, "-subj", "/CN=" + id, "-out", csr}, log);
    openssl(id + " certificate", {"x509", "-req", "-sha256", "-in", csr, "-CA", ca_pem, "-CAkey", ca_key,
                                  "-set_serial", std::to_string(++serial), "-days", d, "-out", f.certificate},
            log);
    fs::remove(csr);
    const fs::path xml = dir / "permissions" / (id + ".xml");
    write_text(xml, permissions_xml(id, chasers, not_before, not_after));
    sign("sign permissions of " + id, xml, f.permissions);
  }
  // Checked as a process would read it, so a broken openssl output is found now, not at a run.
  for (const std::string& id : security_identities(chasers)) {
    const std::string bad = bus::check_security_files(dir.string(), id);
    if (!bad.empty()) throw std::runtime_error(bad);
  }
}

}  // namespace pursuit::tools
