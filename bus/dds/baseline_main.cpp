// pursuit-dds-baseline: the system's message pattern over bare Fast DDS, with no computation, so
// `pursuit bench` can tell what DDS costs from what Pursuit adds. Per cycle: the world writes an
// observation to each of K robots; each robot writes a report to every other robot and waits for
// theirs, then writes an action back; the world waits for all K actions. Same wire types, QoS
// profiles, participant profile, transports and data-sharing setting as DdsBus (bus/dds/dds_bus.cpp
// with the default bus/dds/dds_options.hpp), on topics of their own (baseline/...), so it never
// mixes with a real run and the bench ratio compares like with like.
//
// Start-up hand-shake: a robot announces itself ready (an action with cycle kReady) only when each
// of its writers has matched every remote reader AND each of its readers has matched its remote
// writer(s); the world starts cycle 0 when it has every robot's ready and its own endpoints are all
// matched. A lost sample (best effort) is repaired by resending: the world resends the cycle's
// observation to every robot after kResendMs without all actions, and a robot answers a repeated
// observation by resending its report (and its action if it has acted), so a peer that lost our
// report is never left waiting. Stop: observation with cycle kStop, acknowledged by an action with
// cycle kStop. Every wait is bounded by --timeout (no progress for that long): the process then
// exits 3 with one line naming what it waited for.

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fastdds/dds/core/condition/StatusCondition.hpp>
#include <fastdds/dds/core/condition/WaitSet.hpp>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "bus/dds/dds_options.hpp"  // the real system's defaults (transport, data-sharing)
#include "bus/dds/participant.hpp"   // and its participant set-up
#include "pursuitPubSubTypes.h"

namespace {

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;
using Clock = std::chrono::steady_clock;

volatile sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

constexpr uint32_t kReady = 0xFFFFFFFEu;  // action.cycle: this robot is matched both ways
constexpr uint32_t kStop = 0xFFFFFFFFu;   // observation.cycle: stop; action.cycle: stopping
constexpr int kResendMs = 50;             // a sample lost (best effort) is repaired after this long
constexpr int kPollMs = 10;               // longest single wait: g_stop and deadlines are seen

struct Args {
  std::string role = "all";
  int id = 0;
  int robots = 3;
  int reporters = -1;  // -1 = all robots
  int cycles = 2000;
  int domain = 0;
  std::string profile = "reliable";
  std::string transport = pursuit::bus::DdsOptions{}.transport;
  // auto: as the QoS profiles say, as DdsBus does with bus.data_sharing on; on / off: forced on every
  // endpoint (the lean pattern's two settings).
  std::string data_sharing = pursuit::bus::DdsOptions{}.data_sharing ? "auto" : "off";
  double timeout_s = 20.0;
  std::string qos;  // "" = bus/qos/pursuit_qos.xml, as DdsBus

  /// The [bus] options a DdsBus would have for this run (the participant is set up from them).
  pursuit::bus::DdsOptions bus() const {
    pursuit::bus::DdsOptions o;
    o.domain = domain;
    o.profile = profile;
    o.transport = transport;
    o.data_sharing = data_sharing != "off";
    o.qos_file = qos;
    return o;
  }
};

/// --help was asked for and printed.
struct HelpShown {};

/// The flags, checked; throws CLI::ParseError (--help included) or std::invalid_argument.
Args parse(int argc, char** argv) {
  Args a;
  CLI::App app{"pursuit-dds-baseline: Pursuit's per-cycle message pattern over bare Fast DDS (no computation).\n"
               "Exit 0 done, 2 bad arguments or Fast DDS refused, 3 a wait timed out, 1 a robot failed."};
  app.add_option("--role", a.role, "all (default) forks the K robots and prints one JSON line")
      ->check(CLI::IsMember({"all", "world", "robot"}));
  app.add_option("--id", a.id, "robot id, 1..K (role robot)");
  app.add_option("--robots", a.robots, "robots, 1..15")->check(CLI::Range(1, 15));
  app.add_option("--reporters", a.reporters,
                 "robots 1..R exchange reports, the others only act, as Pursuit's escapee does (default: all K)");
  app.add_option("--cycles", a.cycles, "lockstep cycles to time")->check(CLI::Range(1, 1'000'000'000));
  app.add_option("--domain", a.domain, "DDS domain id")->check(CLI::Range(0, 232));
  app.add_option("--profile", a.profile, "the per_cycle_P QoS profiles")
      ->check(CLI::IsMember({"reliable", "lossy", "best_effort"}));
  app.add_option("--transport", a.transport, "as bus.transport (default: DdsBus's)")
      ->check(CLI::IsMember({"default", "udp", "shm"}));
  app.add_option("--data-sharing", a.data_sharing,
                 "Fast DDS data-sharing: auto (as the QoS profiles say, as DdsBus; the default), on or off (forced everywhere)")
      ->check(CLI::IsMember({"auto", "on", "off"}));
  app.add_option("--qos", a.qos, "QoS profiles (default: bus/qos/pursuit_qos.xml, as DdsBus)");
  app.add_option("--timeout", a.timeout_s, "give up after S seconds without progress")->check(CLI::PositiveNumber);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    std::fputs(app.help().c_str(), stdout);
    throw HelpShown{};
  }
  if (a.reporters < 0) a.reporters = a.robots;
  if (a.reporters > a.robots) throw std::invalid_argument("--reporters must be in [0, --robots]");
  if (a.role == "robot" && (a.id < 1 || a.id > a.robots)) throw std::invalid_argument("--id must be in [1, --robots]");
  if (static_cast<uint32_t>(a.cycles) >= kReady) throw std::invalid_argument("--cycles is too large");
  return a;
}

/// A wait that ran out: main prints the message on one line and exits 3.
struct Timeout : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Deadline of "no progress for --timeout": reset on progress, checked in every loop.
class Watchdog {
 public:
  explicit Watchdog(double seconds) : span_(std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds))) { progress(); }
  void progress() { due_ = Clock::now() + span_; }
  template <class Why>
  void check(const Why& why) const {
    if (Clock::now() > due_) throw Timeout(why());
  }

 private:
  Clock::duration span_;
  Clock::time_point due_;
};

int writer_matches(fdds::DataWriter* w) {
  fdds::PublicationMatchedStatus s;
  w->get_publication_matched_status(s);
  return s.current_count;
}
int reader_matches(fdds::DataReader* r) {
  fdds::SubscriptionMatchedStatus s;
  r->get_subscription_matched_status(s);
  return s.current_count;
}

// One participant set up exactly as DdsBus::Impl::start() does, with the per-cycle profile on
// every baseline topic.
class Node {
 public:
  explicit Node(const Args& a) : profile_("per_cycle_" + a.profile), data_sharing_(a.data_sharing) {
    auto* factory = fdds::DomainParticipantFactory::get_instance();
    const fdds::DomainParticipantQos pqos =
        pursuit::bus::participant_qos(a.bus(), "baseline." + a.role + "." + std::to_string(a.id));
    participant_ = factory->create_participant(a.domain, pqos, nullptr, fdds::StatusMask::none());
    if (!participant_) throw std::runtime_error("Fast DDS refused a participant on domain " + std::to_string(a.domain));
    publisher_ = participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
    subscriber_ = participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
    if (!publisher_ || !subscriber_) throw std::runtime_error("Fast DDS refused a publisher or subscriber");
    fdds::TypeSupport(new pursuit::wire::ObservationPubSubType()).register_type(participant_);
    fdds::TypeSupport(new pursuit::wire::TeamReportPubSubType()).register_type(participant_);
    fdds::TypeSupport(new pursuit::wire::ActionPubSubType()).register_type(participant_);
  }
  ~Node() {
    for (fdds::DataReader* r : readers_) waitset_.detach_condition(r->get_statuscondition());
    participant_->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }
  Node(const Node&) = delete;
  Node& operator=(const Node&) = delete;

  fdds::DataWriter* writer(const std::string& topic, const std::string& type) {
    fdds::DataWriterQos q;
    if (publisher_->get_datawriter_qos_from_profile(profile_ + "_writer", q) != ReturnCode_t::RETCODE_OK) {
      throw std::runtime_error("no QoS profile " + profile_ + "_writer");
    }
    share(q.data_sharing());
    shared_ = shared_ || q.data_sharing().kind() != fdds::OFF;
    fdds::DataWriter* w = publisher_->create_datawriter(get_topic(topic, type), q, nullptr, fdds::StatusMask::none());
    if (!w) throw std::runtime_error("Fast DDS refused a writer on " + topic);
    return w;
  }
  fdds::DataReader* reader(const std::string& topic, const std::string& type) {
    fdds::DataReaderQos q;
    if (subscriber_->get_datareader_qos_from_profile(profile_ + "_reader", q) != ReturnCode_t::RETCODE_OK) {
      throw std::runtime_error("no QoS profile " + profile_ + "_reader");
    }
    share(q.data_sharing());
    fdds::DataReader* r = subscriber_->create_datareader(get_topic(topic, type), q, nullptr, fdds::StatusMask::none());
    if (!r) throw std::runtime_error("Fast DDS refused a reader on " + topic);
    r->get_statuscondition().set_enabled_statuses(fdds::StatusMask::data_available());
    waitset_.attach_condition(r->get_statuscondition());
    readers_.push_back(r);
    return r;
  }
  /// Waits up to `ms` for data on any reader (samples are then taken by the caller).
  void wait(int ms) {
    active_.clear();
    waitset_.wait(active_, eprosima::fastrtps::Duration_t(0, static_cast<uint32_t>(ms) * 1000000u));
  }
  /// True if any of our writers may use data-sharing (Fast DDS uses it where both ends allow it).
  bool shares() const { return shared_; }

 private:
  fdds::Topic* get_topic(const std::string& name, const std::string& type) {
    auto it = topics_.find(name);
    if (it != topics_.end()) return it->second;
    fdds::Topic* t = participant_->create_topic(name, type, fdds::TOPIC_QOS_DEFAULT);
    if (!t) throw std::runtime_error("Fast DDS refused topic " + name);
    topics_[name] = t;
    return t;
  }

  void share(fdds::DataSharingQosPolicy& q) const {
    if (data_sharing_ == "off") q.off();
    if (data_sharing_ == "on") q.automatic();
  }

  std::string profile_;
  std::string data_sharing_;
  bool shared_ = false;
  fdds::DomainParticipant* participant_ = nullptr;
  fdds::Publisher* publisher_ = nullptr;
  fdds::Subscriber* subscriber_ = nullptr;
  std::map<std::string, fdds::Topic*> topics_;
  std::vector<fdds::DataReader*> readers_;
  fdds::WaitSet waitset_;
  fdds::ConditionSeq active_;
};

const std::string kObsType = "pursuit::wire::Observation";
const std::string kReportType = "pursuit::wire::TeamReport";
const std::string kActionType = "pursuit::wire::Action";
std::string topic(const char* kind, int id) { return std::string("baseline/") + kind + "/" + std::to_string(id); }

std::string list_of(const std::vector<int>& ids) {
  std::string s;
  for (int id : ids) s += (s.empty() ? "" : ",") + std::to_string(id);
  return s;
}

void sleep_ms(int ms) { std::this_thread::sleep_for(std::chrono::milliseconds(ms)); }

struct WorldResult {
  double cycles_per_s = 0.0;
  uint64_t resends = 0;           // times the world resent a cycle's observations (a sample lost)
  std::vector<int> unacked_stop;  // robots whose stop acknowledgement never came
  bool data_shared = false;       // the world's observation writers used data-sharing
};

WorldResult run_world(const Args& a) {
  Node node(a);
  std::vector<fdds::DataWriter*> obs;
  std::vector<fdds::DataReader*> actions;
  for (int id = 1; id <= a.robots; ++id) {
    obs.push_back(node.writer(topic("obs", id), kObsType));
    actions.push_back(node.reader(topic("action", id), kActionType));
  }
  pursuit::wire::Observation o;
  pursuit::wire::Action act;
  fdds::SampleInfo info;
  Watchdog dog(a.timeout_s);

  // Hand-shake: every robot ready (it checked its own endpoints both ways), ours matched both ways.
  std::vector<bool> ready(a.robots, false);
  auto not_ready = [&] {
    std::vector<int> ids;
    for (int i = 0; i < a.robots; ++i) {
      if (!ready[i] || writer_matches(obs[i]) < 1 || reader_matches(actions[i]) < 1) ids.push_back(i + 1);
    }
    return ids;
  };
  while (!g_stop && !not_ready().empty()) {
    dog.check([&] { return "world: hand-shake: robots " + list_of(not_ready()) + " not ready (matched both ways) after " + std::to_string(a.timeout_s) + " s"; });
    node.wait(kPollMs);
    for (int i = 0; i < a.robots; ++i) {
      while (actions[i]->take_next_sample(&act, &info) == ReturnCode_t::RETCODE_OK) {
        if (info.valid_data && act.cycle() == kReady && act.robot_id() == i + 1) ready[i] = true;
      }
    }
  }

  auto send = [&](int i, uint32_t cycle) {
    o.cycle(cycle);
    o.robot_id(i + 1);
    obs[i]->write(&o);
  };
  std::vector<bool> got(a.robots, false);
  uint64_t resends = 0;
  const Clock::time_point start = Clock::now();
  for (int c = 0; c < a.cycles && !g_stop; ++c) {
    for (int i = 0; i < a.robots; ++i) send(i, static_cast<uint32_t>(c));
    std::fill(got.begin(), got.end(), false);
    int missing = a.robots;
    Clock::time_point sent = Clock::now();
    dog.progress();
    while (missing > 0 && !g_stop) {
      node.wait(kPollMs);
      for (int i = 0; i < a.robots; ++i) {
        while (actions[i]->take_next_sample(&act, &info) == ReturnCode_t::RETCODE_OK) {
          if (info.valid_data && act.cycle() == static_cast<uint32_t>(c) && !got[i]) {
            got[i] = true;
            missing--;
          }
        }
      }
      if (missing == 0) break;
      dog.check([&] {
        std::vector<int> ids;
        for (int i = 0; i < a.robots; ++i) {
          if (!got[i]) ids.push_back(i + 1);
        }
        return "world: cycle " + std::to_string(c) + ": no action from robots " + list_of(ids) + " after " + std::to_string(a.timeout_s) + " s";
      });
      if (Clock::now() - sent > std::chrono::milliseconds(kResendMs)) {
        // To every robot: one that acted answers with its report again, for a peer that lost it.
        for (int i = 0; i < a.robots; ++i) send(i, static_cast<uint32_t>(c));
        sent = Clock::now();
        resends++;
      }
    }
  }
  WorldResult res;
  const double secs = std::chrono::duration<double>(Clock::now() - start).count();
  res.cycles_per_s = a.cycles / secs;
  res.resends = resends;
  res.data_shared = node.shares();

  // Stop, acknowledged; resent while unacknowledged, for at most 2 s (a robot also gives up alone).
  std::vector<bool> acked(a.robots, false);
  const Clock::time_point stop_due = Clock::now() + std::chrono::seconds(2);
  Clock::time_point sent = Clock::now() - std::chrono::hours(1);
  while (Clock::now() < stop_due) {
    if (std::all_of(acked.begin(), acked.end(), [](bool b) { return b; })) break;
    if (Clock::now() - sent > std::chrono::milliseconds(kResendMs)) {
      for (int i = 0; i < a.robots; ++i) {
        if (!acked[i]) send(i, kStop);
      }
      sent = Clock::now();
    }
    node.wait(kPollMs);
    for (int i = 0; i < a.robots; ++i) {
      while (actions[i]->take_next_sample(&act, &info) == ReturnCode_t::RETCODE_OK) {
        if (info.valid_data && act.cycle() == kStop) acked[i] = true;
      }
    }
  }
  for (int i = 0; i < a.robots; ++i) {
    if (!acked[i]) res.unacked_stop.push_back(i + 1);
  }
  if (g_stop) throw std::runtime_error("world: interrupted");
  return res;
}

int run_robot(const Args& a) {
  Node node(a);
  fdds::DataReader* obs = node.reader(topic("obs", a.id), kObsType);
  // Reporters (Pursuit's chasers) exchange reports; the others (its escapee) only act.
  const bool reports = a.id <= a.reporters;
  fdds::DataWriter* report = reports ? node.writer(topic("report", a.id), kReportType) : nullptr;
  fdds::DataWriter* action = node.writer(topic("action", a.id), kActionType);
  std::vector<fdds::DataReader*> peers;
  std::vector<int> peer_ids;
  for (int id = 1; reports && id <= a.reporters; ++id) {
    if (id == a.id) continue;
    peers.push_back(node.reader(topic("report", id), kReportType));
    peer_ids.push_back(id);
  }
  const std::string me = "robot " + std::to_string(a.id);
  pursuit::wire::Observation o;
  pursuit::wire::TeamReport in;   // peers' reports are taken into this one
  pursuit::wire::TeamReport out;  // ours
  pursuit::wire::Action act;
  out.robot_id(a.id);
  act.robot_id(a.id);
  fdds::SampleInfo info;
  Watchdog dog(a.timeout_s);

  // Hand-shake: matched both ways on every endpoint, then "ready" (resent until cycle 0 comes).
  auto unmatched = [&] {
    std::string s;
    auto add = [&](const std::string& what) { s += (s.empty() ? "" : ", ") + what; };
    if (reader_matches(obs) < 1) add("obs reader");
    if (writer_matches(action) < 1) add("action writer");
    if (report != nullptr && writer_matches(report) < static_cast<int>(peers.size())) {
      add("report writer (" + std::to_string(writer_matches(report)) + " of " + std::to_string(peers.size()) + " readers)");
    }
    for (std::size_t i = 0; i < peers.size(); ++i) {
      if (reader_matches(peers[i]) < 1) add("report reader of robot " + std::to_string(peer_ids[i]));
    }
    return s;
  };
  while (!g_stop && !unmatched().empty()) {
    dog.check([&] { return me + ": hand-shake: unmatched " + unmatched() + " after " + std::to_string(a.timeout_s) + " s"; });
    sleep_ms(2);  // nothing to read yet: no sample is sent to a robot before it is ready
  }
  dog.progress();

  int64_t current = -1;                          // the cycle being answered
  std::vector<int64_t> heard(peers.size(), -1);  // latest report cycle heard from each peer
  bool acted = false;
  Clock::time_point resent = Clock::now() - std::chrono::hours(1);
  while (!g_stop) {
    if (current < 0 && Clock::now() - resent > std::chrono::milliseconds(kResendMs)) {
      act.cycle(kReady);
      action->write(&act);
      resent = Clock::now();
    }
    node.wait(kPollMs);
    while (obs->take_next_sample(&o, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      if (o.cycle() == kStop) {
        act.cycle(kStop);
        action->write(&act);
        // Reliable: let the acknowledgement reach the world before the participant goes.
        action->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(0, 500000000u));
        return 0;
      }
      dog.progress();
      if (static_cast<int64_t>(o.cycle()) == current) {
        // The world resent: something of this cycle was lost. Our report may be what a peer waits for.
        if (report != nullptr) report->write(&out);
        if (acted) action->write(&act);
        continue;
      }
      current = o.cycle();
      acted = false;
      out.cycle(o.cycle());
      if (report != nullptr) report->write(&out);
      resent = Clock::now();
    }
    for (std::size_t i = 0; i < peers.size(); ++i) {
      while (peers[i]->take_next_sample(&in, &info) == ReturnCode_t::RETCODE_OK) {
        if (info.valid_data && in.cycle() != kReady) heard[i] = std::max<int64_t>(heard[i], in.cycle());
      }
    }
    if (current >= 0 && !acted) {
      bool all = true;
      for (int64_t h : heard) all = all && h >= current;
      if (all) {
        act.cycle(static_cast<uint32_t>(current));
        action->write(&act);
        acted = true;
      } else if (Clock::now() - resent > std::chrono::milliseconds(kResendMs)) {
        if (report != nullptr) report->write(&out);  // a peer may have lost ours
        resent = Clock::now();
      }
    }
    dog.check([&] {
      if (current < 0) return me + ": no observation of cycle 0 after " + std::to_string(a.timeout_s) + " s (world not started?)";
      if (acted) return me + ": no observation after cycle " + std::to_string(current) + " for " + std::to_string(a.timeout_s) + " s";
      std::vector<int> ids;
      for (std::size_t i = 0; i < peers.size(); ++i) {
        if (heard[i] < current) ids.push_back(peer_ids[i]);
      }
      return me + ": cycle " + std::to_string(current) + ": no report from robots " + list_of(ids) + " after " + std::to_string(a.timeout_s) + " s";
    });
  }
  throw std::runtime_error(me + ": interrupted");
}

void print_result(const Args& a, const WorldResult& r) {
  const nlohmann::json j = {{"cycles_per_s", r.cycles_per_s}, {"profile", a.profile},   {"robots", a.robots},
                            {"cycles", a.cycles},             {"resends", r.resends},   {"transport", a.transport},
                            {"data_sharing", a.data_sharing}, {"data_shared", r.data_shared}};
  std::printf("%s\n", j.dump().c_str());
  std::fflush(stdout);
}

// Waits for a child at most until `due`; kills it after that. True if it exited 0.
bool reap(pid_t pid, int id, Clock::time_point due) {
  int status = 0;
  while (true) {
    const pid_t r = waitpid(pid, &status, WNOHANG);
    if (r == pid) break;
    if (r < 0) return false;
    if (Clock::now() > due) {
      std::fprintf(stderr, "pursuit-dds-baseline: robot %d did not exit: killed\n", id);
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      return false;
    }
    sleep_ms(5);
  }
  return WIFEXITED(status) && WEXITSTATUS(status) == 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<pid_t> children;
  try {
    const Args a = parse(argc, argv);
    struct sigaction sa {};
    sa.sa_handler = on_signal;
    sigaction(SIGINT, &sa, nullptr);
    sigaction(SIGTERM, &sa, nullptr);
    if (a.role == "robot") return run_robot(a);
    if (a.role == "world") {
      const WorldResult r = run_world(a);
      if (!r.unacked_stop.empty()) throw Timeout("world: no stop acknowledgement from robots " + list_of(r.unacked_stop) + " after 2 s");
      print_result(a, r);
      return 0;
    }
    for (int id = 1; id <= a.robots; ++id) {
      const pid_t pid = fork();
      if (pid < 0) throw std::runtime_error("fork failed");
      if (pid == 0) {
        std::vector<std::string> args = {argv[0], "--role", "robot", "--id", std::to_string(id),
                                               "--robots", std::to_string(a.robots), "--cycles",
                                               std::to_string(a.cycles), "--domain", std::to_string(a.domain),
                                               "--profile", a.profile, "--transport", a.transport,
                                               "--reporters", std::to_string(a.reporters),
                                               "--data-sharing", a.data_sharing,
                                               "--timeout", std::to_string(a.timeout_s)};
        if (!a.qos.empty()) args.insert(args.end(), {"--qos", a.qos});
        std::vector<char*> cargs;
        for (const std::string& s : args) cargs.push_back(const_cast<char*>(s.c_str()));
        cargs.push_back(nullptr);
        execv(argv[0], cargs.data());
        _exit(127);
      }
      children.push_back(pid);
    }
    WorldResult r;
    std::string world_error;
    int rc = 0;
    try {
      r = run_world(a);
    } catch (const Timeout& e) {
      world_error = e.what();
      rc = 3;
    }
    // A robot whose stop acknowledgement was lost (best effort) still exits 0 by itself.
    const Clock::time_point due = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(rc ? 1.0 : a.timeout_s));
    std::vector<int> failed;
    for (std::size_t i = 0; i < children.size(); ++i) {
      if (rc) kill(children[i], SIGTERM);
      if (!reap(children[i], static_cast<int>(i) + 1, due)) failed.push_back(static_cast<int>(i) + 1);
    }
    if (rc) {
      std::fprintf(stderr, "pursuit-dds-baseline: %s\n", world_error.c_str());
      return rc;
    }
    if (!failed.empty()) {
      std::fprintf(stderr, "pursuit-dds-baseline: robots %s failed (see their lines above)\n", list_of(failed).c_str());
      return 1;
    }
    print_result(a, r);
    return 0;
  } catch (const HelpShown&) {
    return 0;
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "pursuit-dds-baseline: %s (see --help)\n", e.what());
    return 2;
  } catch (const Timeout& e) {
    std::fprintf(stderr, "pursuit-dds-baseline: %s\n", e.what());
    for (pid_t pid : children) kill(pid, SIGTERM);
    return 3;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pursuit-dds-baseline: %s\n", e.what());
    for (pid_t pid : children) kill(pid, SIGTERM);
    return 2;
  }
}
