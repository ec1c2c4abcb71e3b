#include "bus/dds/dds_bus.hpp"

#include <fastdds/dds/core/condition/GuardCondition.hpp>
#include <fastdds/dds/core/condition/StatusCondition.hpp>
#include <fastdds/dds/core/condition/WaitSet.hpp>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastdds/rtps/attributes/ServerAttributes.h>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <vector>

#include "bus/dds/convert.hpp"
#include "bus/dds/participant.hpp"
#include "bus/dds/watch_map.hpp"
#include "bus/receive_faults.hpp"
#include "pursuitPubSubTypes.h"

namespace pursuit::bus {
namespace {

// Not `dds`: that alias at any enclosing scope collides with Fast DDS's ::dds namespace.
namespace fdds = eprosima::fastdds::dds;
namespace frtps = eprosima::fastrtps::rtps;
using eprosima::fastrtps::Duration_t;
using eprosima::fastrtps::types::ReturnCode_t;

// spin() wakes at least this often, to see request_stop() (a signal handler can only set a flag).
constexpr Nanos kStopPoll = 10 * kMillis;
// How often spin() reads the liveliness status of the per-robot readers.
constexpr Nanos kLivelinessPoll = 20 * kMillis;
// A reliable per-robot writer empties its history before every kTrimEvery-th sample (see publish).
constexpr uint32_t kTrimEvery = 16;

// How a volatile reliable writer keeps its history short (see DdsBus::Impl::publish).
enum class Trim {
  kNone,              // best effort, or durable: left to Fast DDS
  kEvery,             // per-robot: emptied before every kTrimEvery-th sample
  kWhenAcknowledged,  // status, round, control: emptied before a sample once every reader has all
};

// The wire type, its type support and topic kind of each plain message.
template <class T>
struct WireOf;
template <>
struct WireOf<Experiment> {
  using Type = wire::Experiment;
  using PubSub = wire::ExperimentPubSubType;
  static constexpr Topic kTopic = Topic::kExperiment;
};
template <>
struct WireOf<RobotStatus> {
  using Type = wire::RobotStatus;
  using PubSub = wire::RobotStatusPubSubType;
  static constexpr Topic kTopic = Topic::kStatus;
};
template <>
struct WireOf<Observation> {
  using Type = wire::Observation;
  using PubSub = wire::ObservationPubSubType;
  static constexpr Topic kTopic = Topic::kObservation;
};
template <>
struct WireOf<TeamReport> {
  using Type = wire::TeamReport;
  using PubSub = wire::TeamReportPubSubType;
  static constexpr Topic kTopic = Topic::kReport;
};
template <>
struct WireOf<Action> {
  using Type = wire::Action;
  using PubSub = wire::ActionPubSubType;
  static constexpr Topic kTopic = Topic::kAction;
};
template <>
struct WireOf<WorldState> {
  using Type = wire::WorldState;
  using PubSub = wire::WorldStatePubSubType;
  static constexpr Topic kTopic = Topic::kState;
};
template <>
struct WireOf<RoundResult> {
  using Type = wire::RoundResult;
  using PubSub = wire::RoundResultPubSubType;
  static constexpr Topic kTopic = Topic::kRound;
};
template <>
struct WireOf<Control> {
  using Type = wire::Control;
  using PubSub = wire::ControlPubSubType;
  static constexpr Topic kTopic = Topic::kControl;
};
template <>
struct WireOf<HumanInput> {
  using Type = wire::HumanInput;
  using PubSub = wire::HumanInputPubSubType;
  static constexpr Topic kTopic = Topic::kHuman;
};

// The QoS profile (without _writer/_reader) of a topic kind.
std::string profile_of(Topic t, const DdsOptions& o) {
  if (per_robot(t)) return "per_cycle_" + o.profile;
  return topic_kind_name(t);
}

std::shared_ptr<spdlog::logger> dds_logger() {
  auto log = spdlog::get("dds");
  if (!log) {
    log = spdlog::default_logger()->clone("dds");
    spdlog::register_logger(log);
  }
  return log;
}

Nanos steady_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

class SpinWaker;

template <class Bytes>
ParticipantPrefix prefix_of(const Bytes& guid) {
  ParticipantPrefix p;
  for (std::size_t i = 0; i < p.size(); ++i) p[i] = guid[i];
  return p;
}

// The watch's writers and readers: one topic a process writes at a low rate, read by those that
// must notice its end (the world's pursuit/experiment, read by every robot; each robot's
// pursuit/status, read by the world).
bool watch_topic(Topic t) { return t == Topic::kExperiment || t == Topic::kStatus; }

// The watch's liveliness, the same offered by its writers and requested by its readers (a reader
// requesting a shorter lease than a writer offers is not matched to it).
void set_watch_liveliness(const DdsOptions& opt, fdds::LivelinessQosPolicy* liveliness) {
  liveliness->kind = fdds::MANUAL_BY_TOPIC_LIVELINESS_QOS;
  liveliness->lease_duration = to_duration(opt.watch_lease_ns());
  liveliness->announcement_period = to_duration(opt.watch_lease_ns() / 8);  // unused by MANUAL_BY_TOPIC
}

// One topic of this participant: its writer and reader, each made on first use.
struct Endpoint {
  Endpoint(Topic k, int32_t id) : kind(k), robot_id(id) {}
  virtual ~Endpoint() = default;
  /// Takes every available sample, validates it and delivers it.
  virtual void drain() = 0;

  Topic kind;
  int32_t robot_id;
  fdds::Topic* topic = nullptr;
  fdds::DataWriter* writer = nullptr;
  fdds::DataReader* reader = nullptr;
  std::unique_ptr<fdds::DataReaderListener> listener;  // dispatch = listener only
  std::atomic<bool> pending{false};                     // set by the listener, cleared by spin
  int32_t alive = -1;           // matched writers of the topic at the last liveliness poll (-1: not looked yet)
  int32_t matched_total = 0;    // peer writers ever matched, at that poll
  uint32_t refused_writers = 0;  // peer writers this reader could not match for their QoS, at that poll
  uint32_t refused_readers = 0;  // peer readers this writer could not match for their QoS, at that poll
  Trim trim = Trim::kNone;
  uint32_t writes = 0;  // samples written, for Trim::kEvery
  int watch_slot = -1;  // this per-robot reader's slot in the watch's map, or -1
};

}  // namespace

struct DdsBus::Impl final : FaultSink {
  template <class T>
  struct Typed final : Endpoint {
    Typed(Impl* i, int32_t id) : Endpoint(WireOf<T>::kTopic, id), impl(i) {}
    void drain() override { impl->drain(*this); }
    Impl* impl;
    Handler<T> handler;
    typename WireOf<T>::Type in;   // preallocated: samples are taken into it, no allocation
    typename WireOf<T>::Type out;  // preallocated: samples are converted into it to be written
  };

  // Wakes spin() in listener mode, and hands the watch's liveliness changes to spin(); runs on
  // Fast DDS threads and only sets flags and queues notes.
  class Listener final : public fdds::DataReaderListener {
   public:
    Listener(Impl* impl, Endpoint* ep) : impl_(impl), ep_(ep) {}
    void on_data_available(fdds::DataReader*) override {
      try {
        ep_->pending.store(true);
        impl_->wake();
      } catch (...) {
        // Nothing may escape into Fast DDS; the next poll of spin() still sees `pending`.
      }
    }
    void on_liveliness_changed(fdds::DataReader*, const fdds::LivelinessChangedStatus& status) override {
      try {
        // Fast DDS 2.9.1 reports each change by itself here (the listener's read resets the
        // counts). A lapse is ALIVE -> NOT_ALIVE; a writer removed with its match (alive -1,
        // not-alive 0) is the participant lease's to report, and is not noted.
        const bool lapsed = status.alive_count_change < 0 && status.not_alive_count_change > 0;
        const bool back = status.alive_count_change > 0 && status.not_alive_count_change < 0;
        if (!lapsed && !back) return;
        {
          std::lock_guard<std::mutex> lock(impl_->watch_mutex);
          impl_->watch_notes.push_back({prefix_of(status.last_publication_handle.value), back});
        }
        impl_->wake();
      } catch (...) {
        // Nothing may escape into Fast DDS; a note lost to a failed allocation is the lease's to catch.
      }
    }

   private:
    Impl* impl_;
    Endpoint* ep_;
  };

  struct Timer {
    Nanos due = 0;
    TimerId id = 0;
    std::function<void()> fire;
  };

  explicit Impl(const DdsOptions& o) : opt(o), faults(o.self_id), log(dds_logger()) {}
  ~Impl() override { teardown(); }

  void start();
  void teardown();

  template <class T>
  Typed<T>& endpoint(int32_t id);
  Endpoint& endpoint_of(Topic kind, int32_t id);
  fdds::Topic* topic_for(Endpoint& ep, const std::string& type_name);
  template <class T>
  void make_writer(Typed<T>& ep);
  void make_writer_of(Topic kind, Endpoint& ep);
  fdds::Publisher* publisher_for(Topic kind);
  fdds::Subscriber* subscriber_for(Topic kind);
  void set_partition(const std::string& name);
  template <class T>
  void make_reader(Typed<T>& ep);

  template <class T>
  void publish(const T& msg, int32_t id);
  template <class T>
  void subscribe(int32_t id, Handler<T> handler);
  template <class T>
  void drain(Typed<T>& ep);
  template <class T>
  void handle(int32_t id, const T& msg, const Origin& origin);

  void from(const Origin& origin) override { from_ = origin; }
  void deliver(const Observation& m) override { handle(m.robot_id, m, from_); }
  void deliver(const TeamReport& m) override { handle(m.robot_id, m, from_); }
  void deliver(const Action& m) override { handle(m.robot_id, m, from_); }
  void deliver(const WorldState& m) override { handle(0, m, from_); }
  void lost(const Lost& l) override {
    if (lost_handler) lost_handler(l);
  }
  void poll_liveliness();
  /// The watch: a writer on a watch topic (watch_topic) offers MANUAL_BY_TOPIC liveliness with
  /// DdsOptions::watch_lease_ns(), asserted by a thread of its own; readers of those topics
  /// request the same. Fast DDS's participant lease misses a peer's end where discovery never
  /// reports it (a discovery-server client that the server dropped for a moment is never told
  /// of ends meanwhile: docs/failures.md); the writer's liveliness is checked by each reader
  /// itself, so a lapse is seen anyway. WatchMap says which per-robot topics it takes down.
  void watch_writer(fdds::DataWriter* writer);
  void assert_watched();
  void poll_watch();
  void report(const Liveliness& change);
  /// Discovery matches `writers` writers of `ep`'s topic: alive again if the watch had taken it for
  /// lost and another writer is matched besides the lapsed ones (WatchMap::matched).
  void check_matched(Endpoint& ep, int32_t writers);
  /// Names, once per endpoint and side, a peer that was discovered but not matched for its QoS.
  void poll_incompatible_qos(Endpoint& ep);
  /// Called on each pass of spin(): a pass that comes more than half the participant lease after
  /// the one before means peers may have dropped this participant meanwhile; then reannounce().
  void watch_for_stall();
  /// Sends a new discovery sample for every writer and reader (set_qos with its own QoS).
  void reannounce(Nanos stalled);

  void wake() {
    {
      std::lock_guard<std::mutex> lock(wake_mutex);
      woken = true;
    }
    wake_cv.notify_one();
  }
  bool fire_one_due_timer();
  Nanos next_timer_due() const;
  void wait_and_drain(Nanos timeout);

  DdsOptions opt;
  ReceiveFaults faults;
  Counters counters;
  Handler<Lost> lost_handler;
  Handler<Liveliness> liveliness_handler;
  Nanos next_liveliness_poll = 0;
  std::shared_ptr<spdlog::logger> log;
  uint64_t delivered = 0;
  Nanos last_spin_pass = 0;  // steady ns of spin()'s previous pass (0: none in this spin)
  Nanos lease_ns = 0;        // the participant's lease, read once (0: not yet)
  uint64_t reannouncements = 0;
  std::string incompatible_qos;  // the first peer refused for its QoS, as logged (empty: none)
  Origin current;  // the writer of the sample being handled (Bus::origin)
  int32_t chosen_id = -1;  // the participant id participant_qos chose and holds for us, or -1
  Origin from_;    // the writer of the sample fault injection hands on next

  fdds::DomainParticipant* participant = nullptr;
  fdds::Publisher* publisher = nullptr;    // every topic but pursuit/experiment: in the experiment's partition
  fdds::Subscriber* subscriber = nullptr;
  fdds::Publisher* shared_publisher = nullptr;  // pursuit/experiment: the default partition, seen by every joiner
  fdds::Subscriber* shared_subscriber = nullptr;
  std::string partition;  // set_experiment's; empty: the default partition
  std::map<std::pair<int, int32_t>, std::unique_ptr<Endpoint>> endpoints;  // by (kind, robot id)

  fdds::WaitSet waitset;
  fdds::GuardCondition never;  // keeps the WaitSet non-empty before the first subscription
  std::vector<std::pair<const fdds::Condition*, Endpoint*>> conditions;
  fdds::ConditionSeq active;

  std::mutex wake_mutex;
  std::condition_variable wake_cv;
  bool woken = false;

  std::vector<Timer> timers;
  TimerId next_timer = 1;

  struct WatchNote {
    ParticipantPrefix participant;
    bool alive = false;
  };
  WatchMap watch_map{opt.watch_lease_ns() / 4};  // a lapse is held two assertion periods
  std::mutex watch_mutex;  // guards watch_notes (Listener), watched and asserter_stop (the asserter)
  std::vector<WatchNote> watch_notes;
  std::vector<fdds::DataWriter*> watched;
  bool asserter_stop = false;
  std::condition_variable asserter_cv;
  std::thread asserter;  // asserts the watched writers' liveliness; stopped first in teardown
};

// ---- set-up and tear-down ----

void DdsBus::Impl::start() {
  const std::string bad = opt.check();
  if (!bad.empty()) throw std::runtime_error(bad);
  const std::string qos_path = qos_file_path(opt);
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  const fdds::DomainParticipantQos pqos = participant_qos(opt, "pursuit." + std::to_string(opt.self_id));
  if (opt.participant_id < 0) chosen_id = pqos.wire_protocol().participant_id;  // ours to give back

  // No participant listener: with the default mask it would swallow on_data_available (2.9 trap).
  participant = factory->create_participant(static_cast<fdds::DomainId_t>(opt.domain), pqos, nullptr,
                                            fdds::StatusMask::none());
  if (participant == nullptr) {
    throw std::runtime_error("Fast DDS refused a participant on domain " + std::to_string(opt.domain) +
                             " (participant id " + std::to_string(opt.participant_id) +
                             ", transport " + opt.transport +
                             (opt.security.enabled() ? ", security " + opt.security.dir +
                                                           ": a certificate, key or signature does not verify"
                                                     : std::string()) +
                             ")");
  }
  publisher = participant->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  subscriber = participant->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  if (publisher == nullptr || subscriber == nullptr) {
    throw std::runtime_error("Fast DDS refused a publisher or subscriber");
  }
  // Every profile must be there now, not at the first publish of a topic an hour later.
  for (int k = 0; k < kTopicCount; ++k) {
    const std::string p = profile_of(static_cast<Topic>(k), opt);
    fdds::DataWriterQos wq;
    fdds::DataReaderQos rq;
    if (publisher->get_datawriter_qos_from_profile(p + "_writer", wq) != ReturnCode_t::RETCODE_OK ||
        subscriber->get_datareader_qos_from_profile(p + "_reader", rq) != ReturnCode_t::RETCODE_OK) {
      throw std::runtime_error("bus.qos_file: '" + qos_path + "' lacks profile " + p + "_writer or " +
                               p + "_reader");
    }
  }
  auto reg = [this](auto* pubsub) {
    fdds::TypeSupport type(pubsub);
    if (type.register_type(participant) != ReturnCode_t::RETCODE_OK) {
      throw std::runtime_error("Fast DDS refused type " + type.get_type_name());
    }
  };
  reg(new CheckedType<wire::ExperimentPubSubType>());
  reg(new CheckedType<wire::RobotStatusPubSubType>());
  reg(new CheckedType<wire::ObservationPubSubType>());
  reg(new CheckedType<wire::TeamReportPubSubType>());
  reg(new CheckedType<wire::ActionPubSubType>());
  reg(new CheckedType<wire::WorldStatePubSubType>());
  reg(new CheckedType<wire::RoundResultPubSubType>());
  reg(new CheckedType<wire::ControlPubSubType>());
  reg(new CheckedType<wire::HumanInputPubSubType>());
  waitset.attach_condition(never);
  log->debug("participant {} on domain {} ({}, {}, data-sharing {}, {} discovery, {} dispatch, security {})",
             opt.self_id, opt.domain, opt.profile, opt.transport, opt.data_sharing ? "on" : "off",
             opt.discovery, opt.dispatch, opt.security.enabled() ? opt.security.dir : "off");
}

void DdsBus::Impl::teardown() {
  // The asserter uses the writers: it ends before they go.
  if (asserter.joinable()) {
    {
      std::lock_guard<std::mutex> lock(watch_mutex);
      asserter_stop = true;
    }
    asserter_cv.notify_all();
    asserter.join();
  }
  // Conditions belong to the readers: detach them before the readers go.
  for (const auto& [cond, ep] : conditions) waitset.detach_condition(*cond);
  conditions.clear();
  waitset.detach_condition(never);
  if (participant != nullptr) {
    // The last samples (a robot's bye, the world's last result) must reach their readers before
    // the writers go: deleting a reliable writer drops what is unacknowledged. Bounded in total.
    const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(1000);
    for (const auto& [key, ep] : endpoints) {
      if (ep->writer == nullptr) continue;
      const auto left = std::chrono::duration_cast<std::chrono::nanoseconds>(until - std::chrono::steady_clock::now());
      if (left.count() <= 0) break;
      ep->writer->wait_for_acknowledgments(
          eprosima::fastrtps::Duration_t(0, static_cast<uint32_t>(left.count())));
    }
    participant->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(participant);
    participant = nullptr;
  }
  release_participant_id(chosen_id);
  chosen_id = -1;
  endpoints.clear();  // listeners last: no reader can call them any more
}

// ---- endpoints ----

template <class T>
DdsBus::Impl::Typed<T>& DdsBus::Impl::endpoint(int32_t id) {
  const Topic kind = WireOf<T>::kTopic;
  if (!per_robot(kind)) id = 0;
  auto& slot = endpoints[{static_cast<int>(kind), id}];
  if (!slot) {
    auto ep = std::make_unique<Typed<T>>(this, id);
    typename WireOf<T>::PubSub pubsub;
    ep->topic = topic_for(*ep, pubsub.getName());
    slot = std::move(ep);
  }
  return static_cast<Typed<T>&>(*slot);
}

Endpoint& DdsBus::Impl::endpoint_of(Topic kind, int32_t id) {
  switch (kind) {
    case Topic::kExperiment: return endpoint<Experiment>(id);
    case Topic::kStatus: return endpoint<RobotStatus>(id);
    case Topic::kObservation: return endpoint<Observation>(id);
    case Topic::kReport: return endpoint<TeamReport>(id);
    case Topic::kAction: return endpoint<Action>(id);
    case Topic::kState: return endpoint<WorldState>(id);
    case Topic::kRound: return endpoint<RoundResult>(id);
    case Topic::kControl: return endpoint<Control>(id);
    case Topic::kHuman: return endpoint<HumanInput>(id);
  }
  throw std::invalid_argument("unknown topic kind " + std::to_string(static_cast<int>(kind)));
}

fdds::Topic* DdsBus::Impl::topic_for(Endpoint& ep, const std::string& type_name) {
  const std::string name = topic_name(ep.kind, ep.robot_id);
  fdds::Topic* t = participant->create_topic(name, type_name, fdds::TOPIC_QOS_DEFAULT);
  if (t == nullptr) throw std::runtime_error("Fast DDS refused topic " + name);
  return t;
}

template <class T>
void DdsBus::Impl::make_writer(Typed<T>& ep) {
  if (ep.writer != nullptr) return;
  fdds::DataWriterQos qos;
  publisher->get_datawriter_qos_from_profile(profile_of(ep.kind, opt) + "_writer", qos);
  if (!opt.data_sharing) qos.data_sharing().off();
  const bool watched_writer = opt.watching() && watch_topic(ep.kind);
  if (watched_writer) set_watch_liveliness(opt, &qos.liveliness());
  ep.writer = publisher_for(ep.kind)->create_datawriter(ep.topic, qos, nullptr, fdds::StatusMask::none());
  if (ep.writer == nullptr) throw std::runtime_error("Fast DDS refused a writer on " + ep.topic->get_name());
  if (watched_writer) watch_writer(ep.writer);
  if (qos.reliability().kind == fdds::RELIABLE_RELIABILITY_QOS &&
      qos.durability().kind == fdds::VOLATILE_DURABILITY_QOS) {
    ep.trim = per_robot(ep.kind) ? Trim::kEvery : Trim::kWhenAcknowledged;
  }
}

void DdsBus::Impl::make_writer_of(Topic kind, Endpoint& ep) {
  switch (kind) {
    case Topic::kExperiment: return make_writer(static_cast<Typed<Experiment>&>(ep));
    case Topic::kStatus: return make_writer(static_cast<Typed<RobotStatus>&>(ep));
    case Topic::kObservation: return make_writer(static_cast<Typed<Observation>&>(ep));
    case Topic::kReport: return make_writer(static_cast<Typed<TeamReport>&>(ep));
    case Topic::kAction: return make_writer(static_cast<Typed<Action>&>(ep));
    case Topic::kState: return make_writer(static_cast<Typed<WorldState>&>(ep));
    case Topic::kRound: return make_writer(static_cast<Typed<RoundResult>&>(ep));
    case Topic::kControl: return make_writer(static_cast<Typed<Control>&>(ep));
    case Topic::kHuman: return make_writer(static_cast<Typed<HumanInput>&>(ep));
  }
}

template <class T>
void DdsBus::Impl::make_reader(Typed<T>& ep) {
  if (ep.reader != nullptr) return;
  fdds::DataReaderQos qos;
  subscriber->get_datareader_qos_from_profile(profile_of(ep.kind, opt) + "_reader", qos);
  if (!opt.data_sharing) qos.data_sharing().off();
  const bool watching = opt.watching() && watch_topic(ep.kind);
  if (watching) set_watch_liveliness(opt, &qos.liveliness());
  if (opt.dispatch == "listener" || watching) {
    fdds::StatusMask mask = fdds::StatusMask::none();
    if (opt.dispatch == "listener") mask << fdds::StatusMask::data_available();
    if (watching) mask << fdds::StatusMask::liveliness_changed();
    ep.listener = std::make_unique<Listener>(this, &ep);
    ep.reader = subscriber_for(ep.kind)->create_datareader(ep.topic, qos, ep.listener.get(), mask);
  } else {
    ep.reader = subscriber_for(ep.kind)->create_datareader(ep.topic, qos, nullptr, fdds::StatusMask::none());
  }
  if (ep.reader == nullptr) throw std::runtime_error("Fast DDS refused a reader on " + ep.topic->get_name());
  if (opt.watching() && per_robot(ep.kind)) ep.watch_slot = watch_map.add(ep.kind, ep.robot_id);
  if (opt.dispatch != "listener") {
    fdds::StatusCondition& cond = ep.reader->get_statuscondition();
    cond.set_enabled_statuses(fdds::StatusMask::data_available());
    waitset.attach_condition(cond);
    conditions.emplace_back(&cond, &ep);
  } else {
    ep.pending.store(true);  // samples may have come before the listener could see them
  }
}

// ---- partitions ----

// pursuit/experiment stays in the default partition, so a joiner (and any tool) finds every
// experiment on the domain before it knows which one is its own.
fdds::Publisher* DdsBus::Impl::publisher_for(Topic kind) {
  if (kind != Topic::kExperiment) return publisher;
  if (shared_publisher == nullptr) {
    shared_publisher = participant->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
    if (shared_publisher == nullptr) throw std::runtime_error("Fast DDS refused a publisher for pursuit/experiment");
  }
  return shared_publisher;
}

fdds::Subscriber* DdsBus::Impl::subscriber_for(Topic kind) {
  if (kind != Topic::kExperiment) return subscriber;
  if (shared_subscriber == nullptr) {
    shared_subscriber = participant->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
    if (shared_subscriber == nullptr) throw std::runtime_error("Fast DDS refused a subscriber for pursuit/experiment");
  }
  return shared_subscriber;
}

void DdsBus::Impl::set_partition(const std::string& name) {
  if (name == partition) return;
  fdds::PublisherQos pq = publisher->get_qos();
  pq.partition().clear();
  pq.partition().push_back(name.c_str());
  fdds::SubscriberQos sq = subscriber->get_qos();
  sq.partition().clear();
  sq.partition().push_back(name.c_str());
  if (publisher->set_qos(pq) != ReturnCode_t::RETCODE_OK || subscriber->set_qos(sq) != ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error("Fast DDS refused partition " + name);
  }
  partition = name;
  log->debug("partition {}", name);
}

// A crashed or frozen process stops announcing its participant; once its lease (bus.liveliness_ms,
// set in participant_qos) runs out, every peer removes it, and each reader of its writers loses
// those matches. A lost match is a loss even if another writer is matched: a robot restarted at once
// has its new writer matched before the old one's lease ran out (the count goes 1, 2, 1, or stays 1
// between two polls while the total of matches grows).
//
// Writers offer no liveliness lease of their own (Fast DDS's default, infinite): with a finite one,
// Fast DDS 2.9.1 asserts the writer's liveliness on every sample a reader takes in
// (StatefulReader/StatelessReader::assert_writer_liveliness), and LivelinessManager cancels and
// restarts its timer each time, waking the participant's event thread: about 26 of 68 context
// switches per lockstep cycle, for a signal the participant lease gives anyway (docs/notes/dds.md).
void DdsBus::Impl::poll_liveliness() {
  const Nanos now = steady_ns();
  if (now < next_liveliness_poll) return;
  next_liveliness_poll = now + kLivelinessPoll;
  for (auto& entry : endpoints) poll_incompatible_qos(*entry.second);
  poll_watch();
  if (!liveliness_handler || opt.liveliness_ms == 0) return;
  for (auto& [key, ep] : endpoints) {
    if (ep->reader == nullptr || !per_robot(ep->kind)) continue;
    fdds::SubscriptionMatchedStatus status;
    if (ep->reader->get_subscription_matched_status(status) != ReturnCode_t::RETCODE_OK) continue;
    // Our own writer of the topic matches our reader too; it is not a peer.
    const int32_t own = ep->writer != nullptr ? 1 : 0;
    const int32_t now_matched = std::max(0, status.current_count - own);
    const int32_t total = std::max(0, status.total_count - own);
    const int32_t before = ep->alive;
    const int32_t total_before = ep->matched_total;
    ep->alive = now_matched;
    ep->matched_total = total;
    if (before != now_matched || total_before != total) {
      log->debug("writers of {}: matched {} -> {}, ever matched {} -> {}", topic_name(ep->kind, ep->robot_id), before,
                 now_matched, total_before, total);
    }
    if (before < 0) continue;  // the first look: nothing changed yet
    // Matches lost since the last poll: those added minus the net change.
    const int32_t lost = (total - total_before) - (now_matched - before);
    const bool dropped = lost > 0;
    if (dropped && ep->watch_slot >= 0) watch_map.removed(ep->watch_slot, lost);  // discovery removed them
    const bool alive_again = now_matched > 0 && (dropped || before == 0);
    // Copies: a handler may replace itself.
    if (dropped) {
      const Handler<Liveliness> handler = liveliness_handler;
      handler(Liveliness{ep->kind, ep->robot_id, false});
    }
    if (alive_again && liveliness_handler) {
      const Handler<Liveliness> handler = liveliness_handler;
      handler(Liveliness{ep->kind, ep->robot_id, true});
    }
    if (now_matched > before) check_matched(*ep, now_matched);  // a restart matched after the lapse
  }
}

void DdsBus::Impl::watch_writer(fdds::DataWriter* writer) {
  std::lock_guard<std::mutex> lock(watch_mutex);
  watched.push_back(writer);
  if (asserter.joinable()) return;
  asserter = std::thread([this] { assert_watched(); });
}

// Four assertions a participant lease, eight a watch lease: a hold-up of the process of up to a
// lease leaves the watch alive; the thread, not spin(), asserts, so a node busy outside spin()
// (a Q-table written to a slow disk) is not taken for dead, only a process that stopped.
void DdsBus::Impl::assert_watched() {
  const auto period = std::chrono::nanoseconds(opt.watch_lease_ns() / 8);
  std::unique_lock<std::mutex> lock(watch_mutex);
  while (!asserter_stop) {
    const std::vector<fdds::DataWriter*> writers = watched;
    lock.unlock();
    for (fdds::DataWriter* w : writers) {
      if (w->assert_liveliness() != ReturnCode_t::RETCODE_OK) {
        log->debug("assert_liveliness on {} failed", w->get_topic()->get_name());
      }
    }
    lock.lock();
    asserter_cv.wait_for(lock, period, [this] { return asserter_stop; });
  }
}

void DdsBus::Impl::report(const Liveliness& change) {
  if (!liveliness_handler) return;
  const Handler<Liveliness> handler = liveliness_handler;  // a handler may replace itself
  handler(change);
}

void DdsBus::Impl::poll_watch() {
  std::vector<WatchNote> notes;
  {
    std::lock_guard<std::mutex> lock(watch_mutex);
    notes.swap(watch_notes);
  }
  const Nanos now = steady_ns();
  std::vector<Liveliness> changes;
  for (const WatchNote& note : notes) {
    const ParticipantPrefix& p = note.participant;
    log->debug("watch: the writer of participant {:02x}{:02x}{:02x}{:02x}.{:02x}{:02x}{:02x}{:02x} {}", p[0], p[1],
               p[2], p[3], p[4], p[5], p[6], p[7], note.alive ? "is alive again" : "lapsed");
    for (const Liveliness& change : watch_map.note(note.participant, note.alive, now)) changes.push_back(change);
  }
  for (const Liveliness& change : watch_map.due(now)) changes.push_back(change);
  for (const Liveliness& change : changes) {
    if (change.alive) {
      log->info("writers of {}: their participant's liveliness is back (bus.watch)",
                topic_name(change.topic, change.robot_id));
    } else {
      log->warn("writers of {}: their participant asserted no liveliness for {} ms (bus.watch) although "
                "discovery still matches it: taken for lost (a discovery-server client that the server dropped "
                "for a moment is never told of ends meanwhile)",
                topic_name(change.topic, change.robot_id), opt.watch_lease_ns() / kMillis);
    }
    report(change);
    if (!change.alive) {
      // The matches as of the last poll (at most kLivelinessPoll old): a restart may be one of them.
      auto it = endpoints.find({static_cast<int>(change.topic), change.robot_id});
      if (it != endpoints.end()) check_matched(*it->second, std::max(0, it->second->alive));
    }
  }
}

void DdsBus::Impl::check_matched(Endpoint& ep, int32_t writers) {
  if (ep.watch_slot < 0) return;
  if (const std::optional<Liveliness> back = watch_map.matched(ep.watch_slot, writers)) {
    log->info("writers of {}: another participant's writer of it is matched (a restart): alive again",
              topic_name(ep.kind, ep.robot_id));
    report(*back);
  }
}

namespace {

const char* policy_name(fdds::QosPolicyId_t id) {
  switch (id) {
    case fdds::RELIABILITY_QOS_POLICY_ID: return "reliability";
    case fdds::DURABILITY_QOS_POLICY_ID: return "durability";
    case fdds::DEADLINE_QOS_POLICY_ID: return "deadline";
    case fdds::LIVELINESS_QOS_POLICY_ID: return "liveliness";
    case fdds::OWNERSHIP_QOS_POLICY_ID: return "ownership";
    case fdds::DESTINATIONORDER_QOS_POLICY_ID: return "destination order";
    case fdds::LATENCYBUDGET_QOS_POLICY_ID: return "latency budget";
    case fdds::PRESENTATION_QOS_POLICY_ID: return "presentation";
    case fdds::DATAREPRESENTATION_QOS_POLICY_ID: return "data representation";
    case fdds::DISABLEPOSITIVEACKS_QOS_POLICY_ID: return "disable positive acks";
    default: return "another";
  }
}

}  // namespace

// A peer whose [bus] differs from ours (bus.profile = best_effort on one process, reliable on the
// rest) is discovered but never matched: Fast DDS counts it only in the incompatible-QoS status,
// and without this the robot waited, the world timed out, and neither said why.
void DdsBus::Impl::poll_incompatible_qos(Endpoint& ep) {
  const auto note = [&](const char* side, uint32_t count, fdds::QosPolicyId_t policy) {
    const std::string text = std::to_string(count) + " peer " + side + " of " + topic_name(ep.kind, ep.robot_id) +
                             " not matched: its " + policy_name(policy) + " QoS is incompatible with ours (bus.profile " +
                             opt.profile + "); every process of an experiment needs the same [bus] settings";
    log->error("{}", text);
    if (incompatible_qos.empty()) incompatible_qos = text;
  };
  if (ep.reader != nullptr) {
    fdds::RequestedIncompatibleQosStatus status;
    if (ep.reader->get_requested_incompatible_qos_status(status) == ReturnCode_t::RETCODE_OK &&
        status.total_count > ep.refused_writers) {
      ep.refused_writers = status.total_count;
      note(status.total_count == 1 ? "writer" : "writers", status.total_count, status.last_policy_id);
    }
  }
  if (ep.writer != nullptr) {
    fdds::OfferedIncompatibleQosStatus status;
    if (ep.writer->get_offered_incompatible_qos_status(status) == ReturnCode_t::RETCODE_OK &&
        status.total_count > ep.refused_readers) {
      ep.refused_readers = status.total_count;
      note(status.total_count == 1 ? "reader" : "readers", status.total_count, status.last_policy_id);
    }
  }
}

// ---- data path ----

template <class T>
void DdsBus::Impl::publish(const T& msg, int32_t id) {
  Typed<T>& ep = endpoint<T>(id);
  make_writer(ep);
  if constexpr (std::is_same_v<T, Experiment>) {
    const std::string bad = to_wire(msg, &ep.out);
    if (!bad.empty()) {
      log->error("not published: {}", bad);
      return;
    }
  } else {
    to_wire(msg, &ep.out);
  }
  // A volatile reliable writer of Fast DDS 2.9.1 can keep a sample in its history for good after a
  // reader matched and left (a duplicate robot sent away): the writer removes a sample once every
  // reader has acknowledged it, but this one it never removes, and the history never fills, so
  // KEEP_LAST never pushes it out either. From then on the writer sends, with every sample, a GAP
  // from that old sample to the new one, and the reader walks the whole range under its mutex, one
  // call per sequence number: the kept robot slowed down more with every cycle until its peers
  // lost it (docs/failures.md, "A run slowed after duplicates left").
  // - Per-robot topics: in lockstep a sample is spent once the next one is written (the world
  //   writes observation k+1 only once every action of cycle k came or its deadline passed, and a
  //   chaser acts on cycle k only once the reports of cycle k came or theirs passed), so emptying
  //   the history before a write drops nothing a reader still waits for, and bounds such a GAP to
  //   kTrimEvery sequence numbers.
  // - Status, round results, control: each sample must arrive, so the history is emptied only
  //   when every matched reader has acknowledged all of it; one such sample is written a round.
  // What clear_history returns does not matter: an empty history is an error to it, and a failed
  // trim leaves the history as it was.
  size_t removed = 0;
  if (ep.trim == Trim::kEvery && ++ep.writes % kTrimEvery == 0) {
    ep.writer->clear_history(&removed);
  } else if (ep.trim == Trim::kWhenAcknowledged &&
             ep.writer->wait_for_acknowledgments(Duration_t(0, 0)) == ReturnCode_t::RETCODE_OK) {
    ep.writer->clear_history(&removed);
  }
  if (ep.writer->write(&ep.out) != true) log->warn("write on {} failed", ep.topic->get_name());
}

template <class T>
void DdsBus::Impl::subscribe(int32_t id, Handler<T> handler) {
  Typed<T>& ep = endpoint<T>(id);
  ep.handler = std::move(handler);
  make_reader(ep);
}

template <class T>
void DdsBus::Impl::drain(Typed<T>& ep) {
  fdds::SampleInfo info;
  // Fast DDS skips a sample that does not deserialize (CheckedType) and takes the next one in the
  // same call, without a word: count the skipped ones. A value outside what CDR allows (a bad
  // encapsulation, a boolean octet of 2) is out of range; nothing in its bytes can be trusted, so
  // it is counted against the sender its topic implies.
  uint64_t seen = malformed_samples();
  auto count_undecodable = [&] {
    for (; seen != malformed_samples(); ++seen) {
      const int32_t sender = ep.kind == Topic::kReport || ep.kind == Topic::kAction
                                 ? ep.robot_id
                                 : claimed_sender(typename WireOf<T>::Type{});
      counters.reject(ep.kind, sender, Reject::kOutOfRange);
    }
  };
  while (ep.reader->take_next_sample(&ep.in, &info) == ReturnCode_t::RETCODE_OK) {
    count_undecodable();
    if (!info.valid_data) continue;  // a dispose or unregister notice, not a sample
    T msg;
    if (const std::optional<Reject> reason = from_wire(ep.in, &msg)) {
      counters.reject(ep.kind, claimed_sender(ep.in), *reason);
      continue;
    }
    // The writer's GUID: the nodes trust a topic's samples only from the participant they know.
    Origin origin;
    for (std::size_t i = 0; i < origin.bytes.size(); ++i) origin.bytes[i] = info.publication_handle.value[i];
    if (ep.watch_slot >= 0) {
      if (const std::optional<Liveliness> back = watch_map.sample(ep.watch_slot, prefix_of(origin.bytes))) {
        log->info("writers of {}: a new participant writes it, after the watch took the last one for lost",
                  topic_name(ep.kind, ep.robot_id));
        report(*back);
      }
    }
    if constexpr (std::is_same_v<T, Observation> || std::is_same_v<T, TeamReport> ||
                  std::is_same_v<T, Action> || std::is_same_v<T, WorldState>) {
      faults.receive(msg, counters, *this, origin);
    } else {
      handle(ep.robot_id, msg, origin);
    }
  }
  count_undecodable();
}

template <class T>
void DdsBus::Impl::handle(int32_t id, const T& msg, const Origin& origin) {
  auto it = endpoints.find({static_cast<int>(WireOf<T>::kTopic), per_robot(WireOf<T>::kTopic) ? id : 0});
  if (it == endpoints.end()) return;
  // A copy: the handler may subscribe again, replacing the function that is running.
  const Handler<T> handler = static_cast<Typed<T>&>(*it->second).handler;
  if (!handler) return;
  delivered++;
  current = origin;
  handler(msg);
  current = Origin{};
}

// ---- spin and timers ----

bool DdsBus::Impl::fire_one_due_timer() {
  if (timers.empty()) return false;
  auto first = std::min_element(timers.begin(), timers.end(), [](const Timer& a, const Timer& b) {
    return a.due != b.due ? a.due < b.due : a.id < b.id;
  });
  if (first->due > steady_ns()) return false;
  std::function<void()> fire = std::move(first->fire);
  timers.erase(first);
  fire();
  return true;
}

Nanos DdsBus::Impl::next_timer_due() const {
  Nanos due = INT64_MAX;
  for (const Timer& t : timers) due = std::min(due, t.due);
  return due;
}

void DdsBus::Impl::wait_and_drain(Nanos timeout) {
  if (opt.dispatch == "listener") {
    {
      std::unique_lock<std::mutex> lock(wake_mutex);
      wake_cv.wait_for(lock, std::chrono::nanoseconds(timeout), [this] { return woken; });
      woken = false;
    }
    for (auto& [key, ep] : endpoints) {
      if (ep->reader != nullptr && ep->pending.exchange(false)) ep->drain();
    }
    return;
  }
  active.clear();
  if (waitset.wait(active, to_duration(timeout)) != ReturnCode_t::RETCODE_OK) return;
  for (const fdds::Condition* cond : active) {
    for (const auto& [c, ep] : conditions) {
      if (c == cond) ep->drain();
    }
  }
}

}  // namespace pursuit::bus

namespace pursuit::bus {

DdsBus::DdsBus(const DdsOptions& options) : impl_(std::make_unique<Impl>(options)) { impl_->start(); }
DdsBus::~DdsBus() = default;

int32_t DdsBus::self() const { return impl_->opt.self_id; }

void DdsBus::publish(const Experiment& msg) { impl_->publish(msg, 0); }
void DdsBus::publish(const RobotStatus& msg) { impl_->publish(msg, 0); }
void DdsBus::publish(const Observation& msg) { impl_->publish(msg, msg.robot_id); }
void DdsBus::publish(const TeamReport& msg) { impl_->publish(msg, msg.robot_id); }
void DdsBus::publish(const Action& msg) { impl_->publish(msg, msg.robot_id); }
void DdsBus::publish(const WorldState& msg) { impl_->publish(msg, 0); }
void DdsBus::publish(const RoundResult& msg) { impl_->publish(msg, 0); }
void DdsBus::publish(const Control& msg) { impl_->publish(msg, 0); }
void DdsBus::publish(const HumanInput& msg) { impl_->publish(msg, 0); }

void DdsBus::subscribe(Handler<Experiment> h) { impl_->subscribe(0, std::move(h)); }
void DdsBus::subscribe(Handler<RobotStatus> h) { impl_->subscribe(0, std::move(h)); }
void DdsBus::subscribe(int32_t id, Handler<Observation> h) { impl_->subscribe(id, std::move(h)); }
void DdsBus::subscribe(int32_t id, Handler<TeamReport> h) { impl_->subscribe(id, std::move(h)); }
void DdsBus::subscribe(int32_t id, Handler<Action> h) { impl_->subscribe(id, std::move(h)); }
void DdsBus::subscribe(Handler<WorldState> h) { impl_->subscribe(0, std::move(h)); }
void DdsBus::subscribe(Handler<RoundResult> h) { impl_->subscribe(0, std::move(h)); }
void DdsBus::subscribe(Handler<Control> h) { impl_->subscribe(0, std::move(h)); }
void DdsBus::subscribe(Handler<HumanInput> h) { impl_->subscribe(0, std::move(h)); }
void DdsBus::on_lost(Handler<Lost> h) { impl_->lost_handler = std::move(h); }
void DdsBus::on_liveliness(Handler<Liveliness> h) { impl_->liveliness_handler = std::move(h); }
Origin DdsBus::origin() const { return impl_->current; }

Origin DdsBus::own_origin() const {
  // A writer's origin is its GUID: the participant's 12-byte prefix, then the entity id.
  Origin o;
  if (impl_->participant == nullptr) return o;
  const auto& prefix = impl_->participant->guid().guidPrefix.value;
  for (std::size_t i = 0; i < 12; ++i) o.bytes[i] = prefix[i];
  o.bytes[15] = 1;  // no writer's entity id; never all zero
  return o;
}

int DdsBus::matched_readers(Topic topic, int32_t robot_id) const {
  Endpoint& ep = impl_->endpoint_of(topic, per_robot(topic) ? robot_id : 0);
  impl_->make_writer_of(topic, ep);
  fdds::PublicationMatchedStatus status;
  ep.writer->get_publication_matched_status(status);
  // Our own reader on the topic matches too; it is not a remote one.
  return std::max(0, status.current_count - (ep.reader != nullptr ? 1 : 0));
}

int DdsBus::matched_writers(Topic topic, int32_t robot_id) const {
  Endpoint& ep = impl_->endpoint_of(topic, per_robot(topic) ? robot_id : 0);
  if (ep.reader == nullptr) return 0;
  fdds::SubscriptionMatchedStatus status;
  ep.reader->get_subscription_matched_status(status);
  // Our own writer on the topic matches too; it is not a remote one.
  return std::max(0, status.current_count - (ep.writer != nullptr ? 1 : 0));
}

void DdsBus::set_faults(const FaultParams& faults) { impl_->faults.set(faults); }

void DdsBus::set_experiment(uint64_t experiment_id) {
  if (impl_->opt.security.enabled()) {
    // Secured runs stay in the default partition: with DDS-Security on, Fast DDS 2.9.1 matched the
    // world's observation writers with the robots' readers in the experiment's partition in only
    // about 6 of 10 runs here (the rest never finished the hand-shake). Access control is what
    // keeps strangers out of a secured domain; docs/dds.md says two secured runs need two domains.
    return;
  }
  char name[32];
  std::snprintf(name, sizeof name, "pursuit.%016llx", static_cast<unsigned long long>(experiment_id));
  impl_->set_partition(name);
}

Nanos DdsBus::now() const { return steady_ns(); }

TimerId DdsBus::set_timer(Nanos after, std::function<void()> fire) {
  const TimerId id = impl_->next_timer++;
  impl_->timers.push_back(Impl::Timer{steady_ns() + std::max<Nanos>(after, 0), id, std::move(fire)});
  return id;
}

void DdsBus::cancel_timer(TimerId id) {
  auto& timers = impl_->timers;
  timers.erase(std::remove_if(timers.begin(), timers.end(), [id](const Impl::Timer& t) { return t.id == id; }),
               timers.end());
}

Counters& DdsBus::counters() { return impl_->counters; }

void DdsBus::Impl::watch_for_stall() {
  const Nanos now = steady_ns();
  const Nanos before = last_spin_pass;
  last_spin_pass = now;
  if (before == 0 || participant == nullptr) return;
  if (lease_ns == 0) {
    // The participant's own lease: bus.liveliness_ms's, or Fast DDS's when that is 0.
    const Duration_t d = participant->get_qos().wire_protocol().builtin.discovery_config.leaseDuration;
    lease_ns = d == eprosima::fastrtps::c_TimeInfinite ? INT64_MAX
                                                      : static_cast<Nanos>(d.seconds) * 1'000'000'000 + d.nanosec;
  }
  if (now - before > lease_ns / 2) reannounce(now - before);
}

void DdsBus::Impl::reannounce(Nanos stalled) {
  // A participant frozen past its lease is dropped by its peers with every endpoint they knew of
  // it; they find the participant again from its next announcement, but in Fast DDS 2.9.1 they
  // may never get its readers back (the frozen side still counts them as acknowledged, so it
  // sends nothing). An updated QoS is a new discovery sample, which every peer must acknowledge.
  int told = 0;
  int refused = 0;
  const auto count = [&](ReturnCode_t rc) { rc == ReturnCode_t::RETCODE_OK ? told++ : refused++; };
  for (auto& [key, ep] : endpoints) {
    if (ep->writer != nullptr) count(ep->writer->set_qos(fdds::DataWriterQos(ep->writer->get_qos())));
    if (ep->reader != nullptr) count(ep->reader->set_qos(fdds::DataReaderQos(ep->reader->get_qos())));
  }
  reannouncements++;
  log->info("spin() was held up {} ms, over half the participant lease of {} ms (the process stopped, or a "
            "slow handler): announced {} endpoint(s) again in case peers dropped them{}",
            stalled / kMillis, lease_ns / kMillis, told,
            refused == 0 ? "" : " (" + std::to_string(refused) + " refused by Fast DDS)");
  if (opt.discovery == "server" && stalled > lease_ns) {
    // A discovery-server client hears of a peer's end only from the server, which tells no client
    // it has dropped (Fast DDS 2.9.1 to 3.x, PDPClient): an end while this one was dropped is
    // never seen here, and its matches stay (docs/failures.md).
    log->warn("held up past the lease: the discovery server may have dropped this participant meanwhile, and "
              "a peer that ended in that time would never be seen to end here (a robot then waits for a world "
              "that is gone; pursuit slurm-run stops the robots left running once the world has ended)");
  }
}

bool DdsBus::spin(const std::function<bool()>& done) {
  Impl& im = *impl_;
  im.last_spin_pass = 0;  // time between two spins is the caller's, not a stall
  while (true) {
    im.watch_for_stall();
    if (stop_requested()) return false;
    if (done()) return true;
    im.poll_liveliness();
    if (done()) return true;
    if (im.fire_one_due_timer()) continue;
    const Nanos until_timer = im.next_timer_due() - steady_ns();
    im.wait_and_drain(std::clamp<Nanos>(until_timer, 0, kStopPoll));
  }
}

uint64_t DdsBus::delivered() const { return impl_->delivered; }
uint64_t DdsBus::reannouncements() const { return impl_->reannouncements; }
const std::string& DdsBus::incompatible_qos() const { return impl_->incompatible_qos; }
const DdsOptions& DdsBus::options() const { return impl_->opt; }

}  // namespace pursuit::bus
