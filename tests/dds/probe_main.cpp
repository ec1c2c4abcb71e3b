// pursuit-dds-probe: the second real process of the DDS tests. It runs a DdsBus and
//   --mode echo  answers every sample with a marked copy (see below), prints "ready" once every
//                answer writer has matched a remote reader, and runs until SIGTERM/SIGINT or
//                --seconds pass;
//   --mode idle  subscribes and publishes like echo, prints "ready" at once, runs until a signal;
//   --mode ping  sends --count actions on pursuit/action/2 and waits for each answer on
//                pursuit/action/3 (an echo probe answers), then prints round trips/s as JSON.
// The mark: per-robot samples of robot 2 come back as robot 3; shared samples whose marker field
// (experiment id, robot id, round, sequence) is even come back with it + 1. Odd ones are answers,
// never answered again, so two echo probes cannot loop.

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>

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
    const int rc = a.mode == "ping" ? run_ping(bus, a) : a.mode == "idle" ? run_idle(bus, a) : run_echo(bus, a);
    g_bus.store(nullptr);
    return rc;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pursuit-dds-probe: %s\n", e.what());
    return 2;
  }
}
