// pursuit-dds-baseline: the system's message pattern over bare Fast DDS, with no computation, so
// `pursuit bench` can tell what DDS costs from what Pursuit adds. Per cycle: the world writes an
// observation to each of K robots; each robot writes a report to every other robot and waits for
// theirs, then writes an action back; the world waits for all K actions. Same wire types and QoS
// profiles as DdsBus, on topics of their own (baseline/...), so it never mixes with a real run.
//
//   pursuit-dds-baseline --role world|robot|all --id N --robots K --cycles C --domain D
//                        --profile best_effort|reliable
// --role all forks the K robot processes itself and prints one JSON line with cycles/s.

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

#include <chrono>
#include <cstdio>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "pursuitPubSubTypes.h"

namespace {

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;
using Clock = std::chrono::steady_clock;

volatile sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

struct Args {
  std::string role = "all";
  int id = 0;
  int robots = 3;
  int cycles = 2000;
  int domain = 0;
  std::string profile = "reliable";
};

Args parse(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string k = argv[i];
    if (i + 1 >= argc) throw std::invalid_argument("flag " + k + " needs a value");
    const std::string v = argv[++i];
    if (k == "--role") a.role = v;
    else if (k == "--id") a.id = std::stoi(v);
    else if (k == "--robots") a.robots = std::stoi(v);
    else if (k == "--cycles") a.cycles = std::stoi(v);
    else if (k == "--domain") a.domain = std::stoi(v);
    else if (k == "--profile") a.profile = v;
    else throw std::invalid_argument("unknown flag " + k);
  }
  if (a.role != "world" && a.role != "robot" && a.role != "all") throw std::invalid_argument("--role must be world, robot or all");
  if (a.profile != "reliable" && a.profile != "best_effort") throw std::invalid_argument("--profile must be reliable or best_effort");
  if (a.robots < 1 || a.robots > 15) throw std::invalid_argument("--robots must be in [1, 15]");
  if (a.cycles < 1) throw std::invalid_argument("--cycles must be >= 1");
  if (a.domain < 0 || a.domain > 232) throw std::invalid_argument("--domain must be in [0, 232]");
  return a;
}

// One participant with the per-cycle profile on every baseline topic.
class Node {
 public:
  explicit Node(const Args& a) : profile_("per_cycle_" + a.profile) {
    auto* factory = fdds::DomainParticipantFactory::get_instance();
    const std::string qos = std::string(PURSUIT_QOS_DIR) + "/pursuit_qos.xml";
    if (factory->load_XML_profiles_file(qos) != ReturnCode_t::RETCODE_OK) {
      throw std::runtime_error("cannot load QoS profiles " + qos);
    }
    participant_ = factory->create_participant(a.domain, fdds::PARTICIPANT_QOS_DEFAULT, nullptr,
                                               fdds::StatusMask::none());
    if (!participant_) throw std::runtime_error("Fast DDS refused a participant");
    publisher_ = participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
    subscriber_ = participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
    fdds::TypeSupport(new pursuit::wire::ObservationPubSubType()).register_type(participant_);
    fdds::TypeSupport(new pursuit::wire::TeamReportPubSubType()).register_type(participant_);
    fdds::TypeSupport(new pursuit::wire::ActionPubSubType()).register_type(participant_);
  }
  ~Node() {
    for (fdds::DataReader* r : readers_) waitset_.detach_condition(r->get_statuscondition());
    participant_->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }

  fdds::DataWriter* writer(const std::string& topic, const std::string& type) {
    fdds::DataWriterQos q;
    publisher_->get_datawriter_qos_from_profile(profile_ + "_writer", q);
    return publisher_->create_datawriter(get_topic(topic, type), q, nullptr, fdds::StatusMask::none());
  }
  fdds::DataReader* reader(const std::string& topic, const std::string& type) {
    fdds::DataReaderQos q;
    subscriber_->get_datareader_qos_from_profile(profile_ + "_reader", q);
    fdds::DataReader* r = subscriber_->create_datareader(get_topic(topic, type), q, nullptr, fdds::StatusMask::none());
    r->get_statuscondition().set_enabled_statuses(fdds::StatusMask::data_available());
    waitset_.attach_condition(r->get_statuscondition());
    readers_.push_back(r);
    return r;
  }
  /// Waits up to `ms` for data on any reader.
  void wait(int ms) {
    fdds::ConditionSeq active;
    waitset_.wait(active, eprosima::fastrtps::Duration_t(0, static_cast<uint32_t>(ms) * 1000000u));
  }

 private:
  fdds::Topic* get_topic(const std::string& name, const std::string& type) {
    auto it = topics_.find(name);
    if (it != topics_.end()) return it->second;
    fdds::Topic* t = participant_->create_topic(name, type, fdds::TOPIC_QOS_DEFAULT);
    topics_[name] = t;
    return t;
  }

  std::string profile_;
  fdds::DomainParticipant* participant_ = nullptr;
  fdds::Publisher* publisher_ = nullptr;
  fdds::Subscriber* subscriber_ = nullptr;
  std::map<std::string, fdds::Topic*> topics_;
  std::vector<fdds::DataReader*> readers_;
  fdds::WaitSet waitset_;
};

const std::string kObsType = "pursuit::wire::Observation";
const std::string kReportType = "pursuit::wire::TeamReport";
const std::string kActionType = "pursuit::wire::Action";
std::string topic(const char* kind, int id) { return std::string("baseline/") + kind + "/" + std::to_string(id); }

int matched_writers(fdds::DataWriter* w) {
  fdds::PublicationMatchedStatus s;
  w->get_publication_matched_status(s);
  return s.current_count;
}

// A retry bound: a best-effort sample lost at start-up is sent again after this long.
constexpr int kResendMs = 100;

double run_world(const Args& a) {
  Node node(a);
  std::vector<fdds::DataWriter*> obs;
  std::vector<fdds::DataReader*> actions;
  for (int id = 1; id <= a.robots; ++id) {
    obs.push_back(node.writer(topic("obs", id), kObsType));
    actions.push_back(node.reader(topic("action", id), kActionType));
  }
  auto all_matched = [&] {
    for (fdds::DataWriter* w : obs) {
      if (matched_writers(w) < 1) return false;
    }
    return true;
  };
  while (!all_matched() && !g_stop) node.wait(5);
  pursuit::wire::Observation o;
  pursuit::wire::Action act;
  fdds::SampleInfo info;
  const Clock::time_point start = Clock::now();
  for (int c = 0; c < a.cycles && !g_stop; ++c) {
    o.cycle(static_cast<uint32_t>(c));
    for (int id = 1; id <= a.robots; ++id) {
      o.robot_id(id);
      obs[id - 1]->write(&o);
    }
    std::vector<bool> got(a.robots, false);
    int missing = a.robots;
    Clock::time_point sent = Clock::now();
    while (missing > 0 && !g_stop) {
      node.wait(kResendMs);
      for (int i = 0; i < a.robots; ++i) {
        while (actions[i]->take_next_sample(&act, &info) == ReturnCode_t::RETCODE_OK) {
          if (info.valid_data && act.cycle() == static_cast<uint32_t>(c) && !got[i]) {
            got[i] = true;
            missing--;
          }
        }
      }
      if (missing > 0 && Clock::now() - sent > std::chrono::milliseconds(kResendMs)) {
        for (int id = 1; id <= a.robots; ++id) {
          if (got[id - 1]) continue;
          o.robot_id(id);
          obs[id - 1]->write(&o);
        }
        sent = Clock::now();
      }
    }
  }
  const double secs = std::chrono::duration<double>(Clock::now() - start).count();
  // Tell the robots to stop: an observation with cycle = cycles.
  o.cycle(static_cast<uint32_t>(a.cycles));
  for (int id = 1; id <= a.robots; ++id) {
    o.robot_id(id);
    obs[id - 1]->write(&o);
  }
  return a.cycles / secs;
}

int run_robot(const Args& a) {
  Node node(a);
  fdds::DataReader* obs = node.reader(topic("obs", a.id), kObsType);
  fdds::DataWriter* report = node.writer(topic("report", a.id), kReportType);
  fdds::DataWriter* action = node.writer(topic("action", a.id), kActionType);
  std::vector<fdds::DataReader*> peers;
  for (int id = 1; id <= a.robots; ++id) {
    if (id != a.id) peers.push_back(node.reader(topic("report", id), kReportType));
  }
  pursuit::wire::Observation o;
  pursuit::wire::TeamReport r;
  pursuit::wire::Action act;
  r.robot_id(a.id);
  act.robot_id(a.id);
  fdds::SampleInfo info;
  int64_t current = -1;              // the cycle being answered
  std::vector<int64_t> heard(peers.size(), -1);  // latest report cycle heard from each peer
  bool acted = true;
  Clock::time_point reported = Clock::now();
  while (!g_stop) {
    node.wait(kResendMs);
    while (obs->take_next_sample(&o, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      if (o.cycle() >= static_cast<uint32_t>(a.cycles)) return 0;
      if (static_cast<int64_t>(o.cycle()) == current) {
        if (acted) action->write(&act);  // the world resent: our action was lost
        continue;
      }
      current = o.cycle();
      acted = false;
      r.cycle(o.cycle());
      report->write(&r);
      reported = Clock::now();
    }
    for (std::size_t i = 0; i < peers.size(); ++i) {
      while (peers[i]->take_next_sample(&r, &info) == ReturnCode_t::RETCODE_OK) {
        if (info.valid_data) heard[i] = std::max<int64_t>(heard[i], r.cycle());
      }
    }
    r.robot_id(a.id);
    r.cycle(static_cast<uint32_t>(std::max<int64_t>(current, 0)));
    if (current < 0 || acted) continue;
    bool all = true;
    for (int64_t h : heard) all = all && h >= current;
    if (all) {
      act.cycle(static_cast<uint32_t>(current));
      action->write(&act);
      acted = true;
    } else if (Clock::now() - reported > std::chrono::milliseconds(kResendMs)) {
      report->write(&r);  // a peer may have lost ours
      reported = Clock::now();
    }
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const Args a = parse(argc, argv);
    struct sigaction sa {};
    sa.sa_handler = on_signal;
    sigaction(SIGINT, &sa, nullptr);
    sigaction(SIGTERM, &sa, nullptr);
    if (a.role == "robot") return run_robot(a);
    if (a.role == "world") {
      std::printf("{\"cycles_per_s\":%.1f,\"profile\":\"%s\",\"robots\":%d}\n", run_world(a), a.profile.c_str(), a.robots);
      return 0;
    }
    std::vector<pid_t> children;
    for (int id = 1; id <= a.robots; ++id) {
      const pid_t pid = fork();
      if (pid == 0) {
        const std::vector<std::string> args = {argv[0], "--role", "robot", "--id", std::to_string(id),
                                               "--robots", std::to_string(a.robots), "--cycles",
                                               std::to_string(a.cycles), "--domain", std::to_string(a.domain),
                                               "--profile", a.profile};
        std::vector<char*> cargs;
        for (const std::string& s : args) cargs.push_back(const_cast<char*>(s.c_str()));
        cargs.push_back(nullptr);
        execv(argv[0], cargs.data());
        _exit(127);
      }
      if (pid > 0) children.push_back(pid);
    }
    const double rate = run_world(a);
    int failed = 0;
    for (pid_t pid : children) {
      if (g_stop) kill(pid, SIGTERM);
      int status = 0;
      waitpid(pid, &status, 0);
      failed += !(WIFEXITED(status) && WEXITSTATUS(status) == 0);
    }
    std::printf("{\"cycles_per_s\":%.1f,\"profile\":\"%s\",\"robots\":%d}\n", rate, a.profile.c_str(), a.robots);
    return failed == 0 ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pursuit-dds-baseline: %s\n", e.what());
    return 2;
  }
}
