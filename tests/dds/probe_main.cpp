// pursuit-dds-probe: the second real process of the DDS tests. It runs a DdsBus and
//   --mode echo  answers every sample with a marked copy (see below), prints "ready" once every
//                answer writer has matched a remote reader, and runs until SIGTERM/SIGINT or
//                --seconds pass;
//   --mode idle  subscribes and publishes like echo, prints "ready" at once, runs until a signal;
//   --mode ping  sends --count actions on pursuit/action/2 and waits for each answer on
//                pursuit/action/3 (an echo probe answers), then prints round trips/s as JSON;
//   --mode intrude  the hostile participant of the security tests: reads every --read KIND[:ID]
//                and writes every --write KIND[:ID] (a sample each 20 ms), prints "ready" once set
//                up, "matched read KIND[:ID]" when a reader of its first matches a remote writer,
//                and at SIGTERM or after --seconds prints JSON: samples received, the most remote
//                readers any of its writers matched, and the endpoints DDS refused it.
//   --mode rogue  a hostile participant inside a running experiment (--experiment HEX, joined to its
//                partition, no security): every 20 ms it sends what issue 11's tester sent, with the
//                experiment's own id where that is the harder case: a stop with experiment id 0, a
//                last RoundResult claiming to be the world, observations to chaser 2 for round 4e9
//                and for the current cycles, chaser 1's report with a pose of 1e10, and an action of
//                chaser 2; prints "ready" once set up, and at SIGTERM or after --seconds prints JSON
//                with the samples written.
// --security DIR [--identity NAME] signs it in with an identity of `pursuit security init`.
// The mark: per-robot samples of robot 2 come back as robot 3; shared samples whose marker field
// (experiment id, robot id, round, sequence) is even come back with it + 1. Odd ones are answers,
// never answered again, so two echo probes cannot loop.

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "bus/dds/dds_bus.hpp"

namespace {

using namespace pursuit::bus;

std::atomic<DdsBus*> g_bus{nullptr};

void on_signal(int) {
  if (DdsBus* bus = g_bus.load()) bus->request_stop();
}

struct Args {
  DdsOptions bus;
  std::string mode = "echo";
  int count = 1000;
  double seconds = 30.0;
  std::vector<std::string> reads;   // intrude: KIND[:ID]
  std::vector<std::string> writes;  // intrude: KIND[:ID]
  uint64_t experiment = 0;          // rogue: the experiment it attacks
};

Args parse(int argc, char** argv) {
  Args a;
  a.bus.self_id = 1;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i];
    const std::string v = argv[i + 1];
    if (k == "--domain") a.bus.domain = std::stoi(v);
    else if (k == "--transport") a.bus.transport = v;
    else if (k == "--data-sharing") a.bus.data_sharing = v == "1" || v == "on";
    else if (k == "--profile") a.bus.profile = v;
    else if (k == "--dispatch") a.bus.dispatch = v;
    else if (k == "--discovery") a.bus.discovery = v;
    else if (k == "--peers") a.bus.peers = v;
    else if (k == "--id") a.bus.self_id = std::stoi(v);
    else if (k == "--mode") a.mode = v;
    else if (k == "--count") a.count = std::stoi(v);
    else if (k == "--seconds") a.seconds = std::stod(v);
    else if (k == "--security") a.bus.security.dir = v;
    else if (k == "--identity") a.bus.security.identity = v;
    else if (k == "--read") a.reads.push_back(v);
    else if (k == "--write") a.writes.push_back(v);
    else if (k == "--experiment") a.experiment = std::stoull(v, nullptr, 16);
    else throw std::invalid_argument("unknown flag " + k);
  }
  return a;
}

// Answers every original sample with its marked copy.
void subscribe_echo(DdsBus& bus) {
  bus.subscribe([&bus](const Experiment& m) {
    if (m.experiment_id % 2 != 0) return;
    Experiment e = m;
    e.experiment_id++;
    bus.publish(e);
  });
  bus.subscribe([&bus](const RobotStatus& m) {
    if (m.robot_id != 2) return;
    RobotStatus e = m;
    e.robot_id = 3;
    bus.publish(e);
  });
  bus.subscribe(2, [&bus](const Observation& m) {
    Observation e = m;
    e.robot_id = 3;
    bus.publish(e);
  });
  bus.subscribe(2, [&bus](const TeamReport& m) {
    TeamReport e = m;
    e.robot_id = 3;
    bus.publish(e);
  });
  bus.subscribe(2, [&bus](const Action& m) {
    Action e = m;
    e.robot_id = 3;
    bus.publish(e);
  });
  bus.subscribe([&bus](const WorldState& m) {
    if (m.round % 2 != 0) return;
    WorldState e = m;
    e.round++;
    bus.publish(e);
  });
  bus.subscribe([&bus](const RoundResult& m) {
    if (m.round % 2 != 0) return;
    RoundResult e = m;
    e.round++;
    bus.publish(e);
  });
  bus.subscribe([&bus](const Control& m) {
    if (m.sequence % 2 != 0) return;
    Control e = m;
    e.sequence++;
    bus.publish(e);
  });
  bus.subscribe([&bus](const HumanInput& m) {
    if (m.sequence % 2 != 0) return;
    HumanInput e = m;
    e.sequence++;
    bus.publish(e);
  });
}

int run_echo(DdsBus& bus, const Args& a) {
  subscribe_echo(bus);
  const Nanos end = bus.now() + static_cast<Nanos>(a.seconds * 1e9);
  auto all_matched = [&bus] {
    for (Topic t : {Topic::kExperiment, Topic::kStatus, Topic::kObservation, Topic::kReport,
                    Topic::kAction, Topic::kState, Topic::kRound, Topic::kControl, Topic::kHuman}) {
      if (bus.matched_readers(t, 3) < 1) return false;
    }
    return true;
  };
  if (!bus.spin([&] { return all_matched() || bus.now() > end; }) || !all_matched()) {
    std::fprintf(stderr, "probe: answer writers never matched a reader\n");
    return bus.stop_requested() ? 0 : 3;
  }
  std::printf("ready %d\n", static_cast<int>(getpid()));
  std::fflush(stdout);
  bus.spin([&] { return bus.now() > end; });
  return 0;
}

// Readers and a writer of its own, no peer needed: for the clean-exit test.
int run_idle(DdsBus& bus, const Args& a) {
  subscribe_echo(bus);
  bus.publish(Experiment{1, "idle"});
  std::printf("ready %d\n", static_cast<int>(getpid()));
  std::fflush(stdout);
  const Nanos end = bus.now() + static_cast<Nanos>(a.seconds * 1e9);
  bus.spin([&] { return bus.now() > end; });
  return 0;
}

int run_ping(DdsBus& bus, const Args& a) {
  uint32_t answered = 0;
  bool got = false;
  bus.subscribe(3, [&](const Action& m) {
    if (m.cycle == answered) got = true;
  });
  // The echo probe waits until each of its answer writers has a reader: give it all of them.
  bus.subscribe([](const Experiment&) {});
  bus.subscribe([](const RobotStatus&) {});
  bus.subscribe(3, [](const Observation&) {});
  bus.subscribe(3, [](const TeamReport&) {});
  bus.subscribe([](const WorldState&) {});
  bus.subscribe([](const RoundResult&) {});
  bus.subscribe([](const Control&) {});
  bus.subscribe([](const HumanInput&) {});
  const Nanos end = bus.now() + static_cast<Nanos>(a.seconds * 1e9);
  bus.spin([&] { return bus.matched_readers(Topic::kAction, 2) >= 1 || bus.now() > end; });
  // The first sample after matching can be lost: send the first action until it is answered.
  Action ping;
  ping.robot_id = 2;
  ping.move = Move::kForward;
  Nanos next_send = 0;
  bus.spin([&] {
    if (got) return true;
    if (bus.now() >= next_send) {
      bus.publish(ping);
      next_send = bus.now() + 50 * kMillis;
    }
    return bus.now() > end;
  });
  if (!got) {
    std::fprintf(stderr, "probe: no echo answered\n");
    return 3;
  }
  const Nanos start = bus.now();
  for (answered = 1; answered <= static_cast<uint32_t>(a.count); ++answered) {
    got = false;
    ping.cycle = answered;
    bus.publish(ping);
    if (!bus.spin([&] { return got || bus.now() > end; }) || !got) {
      std::fprintf(stderr, "probe: round trip %u unanswered\n", answered);
      return 3;
    }
  }
  const double secs = static_cast<double>(bus.now() - start) / 1e9;
  std::printf("{\"round_trips_per_s\":%.0f,\"dispatch\":\"%s\",\"profile\":\"%s\",\"transport\":\"%s\","
              "\"data_sharing\":%s}\n",
              a.count / secs, a.bus.dispatch.c_str(), a.bus.profile.c_str(), a.bus.transport.c_str(),
              a.bus.data_sharing ? "true" : "false");
  return 0;
}

// "report:1" -> (report, 1); "round" -> (round, 0).
std::pair<Topic, int32_t> parse_endpoint(const std::string& text) {
  const std::size_t colon = text.find(':');
  Topic kind{};
  if (!parse_topic_kind(text.substr(0, colon), &kind)) throw std::invalid_argument("unknown topic kind in " + text);
  return {kind, colon == std::string::npos ? 0 : std::stoi(text.substr(colon + 1))};
}

// The experiment id of every forged sample, so the intruder does not count its own (its readers
// match its writers).
constexpr uint64_t kForgedExperiment = 0x5eed5eed5eed5eedULL;

template <class T>
constexpr bool kPerRobot = std::is_same_v<T, Observation> || std::is_same_v<T, TeamReport> || std::is_same_v<T, Action>;

// One sample claiming to be robot `id` (the world for shared topics), as an intruder would send it.
template <class T>
void publish_forged(DdsBus& bus, int32_t id, uint32_t cycle) {
  T m;
  m.experiment_id = kForgedExperiment;
  if constexpr (kPerRobot<T> || std::is_same_v<T, RobotStatus>) m.robot_id = id;
  if constexpr (kPerRobot<T>) m.cycle = cycle;
  if constexpr (std::is_same_v<T, Control>) m.command = Command::kStop;
  bus.publish(m);
}

template <class T>
void count_into(DdsBus& bus, int32_t id, uint64_t* received) {
  auto h = Handler<T>([received](const T& m) {
    if (m.experiment_id != kForgedExperiment) ++*received;
  });
  if constexpr (kPerRobot<T>) {
    bus.subscribe(id, h);
  } else {
    (void)id;
    bus.subscribe(h);
  }
}

// Calls f(T{}) with the plain message type T of a topic kind.
template <class F>
void with_type(Topic kind, F&& f) {
  switch (kind) {
    case Topic::kExperiment: return f(Experiment{});
    case Topic::kStatus: return f(RobotStatus{});
    case Topic::kObservation: return f(Observation{});
    case Topic::kReport: return f(TeamReport{});
    case Topic::kAction: return f(Action{});
    case Topic::kState: return f(WorldState{});
    case Topic::kRound: return f(RoundResult{});
    case Topic::kControl: return f(Control{});
    case Topic::kHuman: return f(HumanInput{});
  }
}

// Prints "ready <pid>", then calls send() every 20 ms until `seconds` pass or a stop signal.
void send_every_20ms(DdsBus& bus, double seconds, const std::function<void()>& send) {
  std::printf("ready %d\n", static_cast<int>(getpid()));
  std::fflush(stdout);
  Nanos next_send = 0;
  const Nanos end = bus.now() + static_cast<Nanos>(seconds * 1e9);
  bus.spin([&] {
    if (bus.now() >= next_send) {
      send();
      next_send = bus.now() + 20 * kMillis;
    }
    return bus.now() > end;
  });
}

int run_intrude(DdsBus& bus, const Args& a) {
  uint64_t received = 0;
  std::vector<std::string> refused;
  struct Reader {
    std::string text;  // as given: KIND[:ID]
    Topic kind;
    int32_t id;
    bool announced = false;
  };
  std::vector<Reader> readers;
  for (const std::string& r : a.reads) {
    const auto [kind, id] = parse_endpoint(r);
    try {
      with_type(kind, [&, id = id](auto m) { count_into<decltype(m)>(bus, id, &received); });
      readers.push_back({r, kind, id});
    } catch (const std::runtime_error&) {
      refused.push_back("read " + r);  // access control: Fast DDS refused the reader
    }
  }
  std::vector<std::pair<Topic, int32_t>> writers;
  for (const std::string& w : a.writes) {
    const auto endpoint = parse_endpoint(w);
    try {
      bus.matched_readers(endpoint.first, endpoint.second);  // creates the writer
      writers.push_back(endpoint);
    } catch (const std::runtime_error&) {
      refused.push_back("write " + w);
    }
  }
  int matched = 0;
  uint32_t cycle = 0;
  send_every_20ms(bus, a.seconds, [&] {
    ++cycle;
    for (Reader& r : readers) {
      if (r.announced || bus.matched_writers(r.kind, r.id) < 1) continue;
      r.announced = true;
      std::printf("matched read %s\n", r.text.c_str());
      std::fflush(stdout);
    }
    for (const auto& [kind, id] : writers) {
      matched = std::max(matched, bus.matched_readers(kind, id));
      with_type(kind, [&, id = id](auto m) { publish_forged<decltype(m)>(bus, id, cycle); });
    }
  });
  std::string list;
  for (const std::string& r : refused) list += (list.empty() ? "\"" : ",\"") + r + "\"";
  std::printf("{\"received\":%llu,\"matched\":%d,\"written\":%u,\"refused\":[%s]}\n",
              static_cast<unsigned long long>(received), matched, writers.empty() ? 0 : cycle, list.c_str());
  std::fflush(stdout);
  return 0;
}

int run_rogue(DdsBus& bus, const Args& a) {
  if (a.experiment == 0) throw std::invalid_argument("--mode rogue needs --experiment HEX");
  bus.set_experiment(a.experiment);
  // Make every writer now, so the run's readers have matched them before the run starts.
  for (const auto& [kind, id] : std::vector<std::pair<Topic, int32_t>>{
           {Topic::kControl, 0}, {Topic::kRound, 0}, {Topic::kObservation, 2}, {Topic::kReport, 1},
           {Topic::kAction, 2}}) {
    bus.matched_readers(kind, id);
  }
  uint32_t written = 0;
  uint32_t cycle = 0;
  send_every_20ms(bus, a.seconds, [&] {
    cycle = (cycle + 1) % 80;
    Control stop;  // experiment id 0: once meant "every experiment"
    stop.experiment_id = 0;
    stop.command = Command::kStop;
    bus.publish(stop);
    RoundResult last;  // "the run is over": robots that believed it would save and leave
    last.experiment_id = a.experiment;
    last.round = 1;
    last.last = true;
    bus.publish(last);
    Observation far;  // a round far ahead: once made chaser 2 ignore the real ones for good
    far.experiment_id = a.experiment;
    far.robot_id = 2;
    far.round = 4000000000u;
    bus.publish(far);
    Observation early = far;  // the current cycles, before the world: once steered chaser 2
    early.round = 1;
    early.cycle = cycle;
    early.pose.x = 10.0;
    early.pose.y = 10.0;
    bus.publish(early);
    TeamReport huge;  // a finite pose far outside the arena
    huge.experiment_id = a.experiment;
    huge.robot_id = 1;
    huge.round = 1;
    huge.cycle = cycle;
    huge.pose.x = 1e10;
    huge.pose.y = -1e10;
    bus.publish(huge);
    Action act;  // chaser 2's action, from someone else
    act.experiment_id = a.experiment;
    act.robot_id = 2;
    act.round = 1;
    act.cycle = cycle;
    bus.publish(act);
    written += 6;
  });
  std::printf("{\"written\":%u}\n", written);
  std::fflush(stdout);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const Args a = parse(argc, argv);
    DdsBus bus(a.bus);
    g_bus.store(&bus);
    struct sigaction sa {};
    sa.sa_handler = on_signal;
    sigaction(SIGTERM, &sa, nullptr);
    sigaction(SIGINT, &sa, nullptr);
    const int rc = a.mode == "ping"      ? run_ping(bus, a)
                   : a.mode == "idle"    ? run_idle(bus, a)
                   : a.mode == "intrude" ? run_intrude(bus, a)
                   : a.mode == "rogue"   ? run_rogue(bus, a)
                                         : run_echo(bus, a);
    g_bus.store(nullptr);
    return rc;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pursuit-dds-probe: %s\n", e.what());
    return 2;
  }
}
