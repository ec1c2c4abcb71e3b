// Writes the seed files of the wire and Q-table corpora (tests/fuzz/corpus/): valid samples of
// every wire type as the bus serializes them, and a small table as save_qtable writes it. Run it
// again only when a wire type or the Q-table format changes:
//   build/fuzz/tests/fuzz/fuzz_make_corpus tests/fuzz/corpus
// The config and sweep seeds are copies of files under examples/.

#include <cstdio>
#include <fstream>
#include <string>

#include "agents/q_table_file.hpp"
#include "bus/dds/convert.hpp"
#include "pursuitPubSubTypes.h"

namespace pursuit::bus {
namespace {

std::string g_dir;

bool write_file(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out << bytes;
  return static_cast<bool>(out);
}

// The wire target's input: type index, topic robot id, then the serialized payload.
template <class PubSub, class T>
bool seed(int index, const char* name, int8_t topic_id, const T& msg) {
  PubSub type;
  typename PubSub::type w;
  if constexpr (std::is_same_v<T, Experiment>) {
    if (!to_wire(msg, &w).empty()) return false;
  } else {
    to_wire(msg, &w);
  }
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.m_typeSize);
  if (!type.serialize(&w, &payload)) return false;
  std::string bytes{static_cast<char>(index), static_cast<char>(topic_id)};
  bytes.append(reinterpret_cast<const char*>(payload.data), payload.length);
  return write_file(g_dir + "/wire/" + name, bytes);
}

bool wire_seeds() {
  Pose pose{12.5, 40.25, 0.75};
  Observation obs;
  obs.experiment_id = 7;
  obs.round = 3;
  obs.cycle = 41;
  obs.robot_id = 2;
  obs.pose = pose;
  obs.speed = 1.5;
  obs.percept_count = 2;
  obs.percepts[0] = Percept{kEscapeeId, Role::kEscapee, kFarField, 80.0, -0.5};
  obs.percepts[1] = Percept{1, Role::kChaser, kFarField | kNearField, 9.0, 1.25};
  obs.wall_distance = 30.0;
  obs.round_over = true;
  obs.captured = true;
  obs.captor = 1;
  TeamReport report;
  report.experiment_id = 7;
  report.robot_id = 2;
  report.pose = pose;
  report.escapee_seen = true;
  report.escapee_distance = 80.0;
  Action action;
  action.experiment_id = 7;
  action.robot_id = 2;
  action.move = Move::kSteer;
  action.turn = 0.25;
  action.trace.mate = 3;
  action.trace.reports = 0b110;
  WorldState state;
  state.experiment_id = 7;
  state.robot_count = 2;
  state.robots[0] = RobotPose{kEscapeeId, pose};
  state.robots[1] = RobotPose{1, Pose{1.0, 2.0, -3.0}};
  state.sees[1] = 1;
  state.acted = 3;
  RobotStatus status;
  status.experiment_id = 7;
  status.robot_id = 1;
  status.kind = StatusKind::kReady;
  status.link_count = 1;
  status.links[0].sender = 2;
  status.links[0].dropped = 4;
  RoundResult result;
  result.experiment_id = 7;
  result.round = 3;
  result.captured = true;
  result.captor = 2;
  Control control;
  control.experiment_id = 7;
  control.command = Command::kEscapeeStrategy;
  control.strategy = EscapeeStrategy::kRandom;
  HumanInput human;
  human.experiment_id = 7;
  human.keys = kKeyUp | kKeyLeft;
  namespace w = wire;
  return seed<w::ExperimentPubSubType>(0, "experiment", 0, Experiment{7, "[run]\nseed = 3\n"}) &&
         seed<w::RobotStatusPubSubType>(1, "status", 0, status) &&
         seed<w::ObservationPubSubType>(2, "observation", 2, obs) &&
         seed<w::TeamReportPubSubType>(3, "report", 2, report) &&
         seed<w::ActionPubSubType>(4, "action", 2, action) &&
         seed<w::WorldStatePubSubType>(5, "state", 0, state) &&
         seed<w::RoundResultPubSubType>(6, "round", 0, result) &&
         seed<w::ControlPubSubType>(7, "control", 0, control) &&
         seed<w::HumanInputPubSubType>(8, "human", 0, human);
}

// The Q-table target's input: flags (1: fix the checksum, 2: expect the header's shape), the file.
bool qtable_seed() {
  agents::QTable table(4, 3);
  table.randomize(11, 1, 0.5);
  table.set_rounds_trained(12);
  const std::string path = g_dir + "/qtable/chaser-1.qtable.tmp-seed";
  if (!agents::save_qtable(path, table, 0x5eedULL, 11).empty()) return false;
  std::ifstream in(path, std::ios::binary);
  const std::string file((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::remove(path.c_str());
  return write_file(g_dir + "/qtable/saved", std::string(1, '\0') + file) &&
         write_file(g_dir + "/qtable/saved-own-shape", std::string(1, '\3') + file);
}

}  // namespace
}  // namespace pursuit::bus

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s CORPUS_DIR (with wire/ and qtable/ folders)\n", argv[0]);
    return 2;
  }
  pursuit::bus::g_dir = argv[1];
  if (!pursuit::bus::wire_seeds() || !pursuit::bus::qtable_seed()) {
    std::fprintf(stderr, "%s: cannot write the seed files\n", argv[1]);
    return 1;
  }
  return 0;
}
