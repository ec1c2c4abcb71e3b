// Recordings: the --record policy, the writer and reader round trip (every field of a cycle), foreign
// and damaged files refused with the file named, a recorded in-process run that agrees with its
// rounds.csv, and the replay source's playhead (seek, step, back, rounds, next capture) with the
// sights and traces each frame shows.

#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <limits>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "tools/config.hpp"
#include "tools/experiment.hpp"
#include "tools/profiles.hpp"
#include "tools/recording.hpp"
#include "tools/render.hpp"
#include "tools/replay_source.hpp"
#include "tools/state_source.hpp"
#include "tools/web_view.hpp"

#include <nlohmann/json.hpp>

#include <sqlite3.h>

namespace pursuit::tools {
namespace {
namespace fs = std::filesystem;

class RecordingTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("pursuit-recording-" + std::to_string(::getpid()) + "-" +
                                         ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);
  }
  // A 6-round in-process run (seed 11, 150 cycles at most) into dir_/run, recorded by `policy`.
  int recorded_run(const std::string& policy) {
    ExperimentConfig config = load_config(kDefaultProfile, {"run.rounds=6", "run.eval_rounds=0", "run.seed=11",
                                                            "world.max_cycles=150", "run.fresh=true",
                                                            "run.qtable_dir=\"" + (dir_ / "q").string() + "\""});
    RunOptions options;
    options.out_dir = (dir_ / "run").string();
    options.progress = false;
    options.plot = false;
    options.print_summary = false;
    options.record = policy;
    return run_inprocess(config, options).exit_code;
  }
  fs::path dir_;
};

world::RoundRecord round_record(uint32_t round, bool evaluation, uint32_t training_round) {
  world::RoundRecord r;
  r.round = round;
  r.evaluation = evaluation;
  r.training_round = training_round;
  return r;
}

bus::Observation observation(uint32_t round, uint32_t cycle, int32_t id, double x) {
  bus::Observation o;
  o.round = round;
  o.cycle = cycle;
  o.robot_id = id;
  o.pose = {x, 2.0 * x, 0.25 * cycle};
  o.speed = id == bus::kEscapeeId ? 10.0 : 5.0;
  return o;
}

TEST(RecordPolicyTest, ReadsItsFourFormsAndNamesWhatIsWrong) {
  std::string why;
  EXPECT_EQ(RecordPolicy::parse("none", &why)->kind, RecordPolicy::Kind::kNone);
  EXPECT_EQ(RecordPolicy::parse("eval", &why)->kind, RecordPolicy::Kind::kEval);
  EXPECT_EQ(RecordPolicy::parse("all", &why)->kind, RecordPolicy::Kind::kAll);
  const auto every = RecordPolicy::parse("every:25", &why);
  ASSERT_TRUE(every);
  EXPECT_EQ(every->every, 25u);
  EXPECT_EQ(every->text(), "every:25");
  for (const char* bad : {"every:0", "every:", "every:-3", "every:2x", "sometimes", ""}) {
    why.clear();
    EXPECT_FALSE(RecordPolicy::parse(bad, &why)) << bad;
    EXPECT_NE(why.find(std::string("'") + bad + "'"), std::string::npos) << why;
  }
}

TEST(RecordPolicyTest, ChoosesTheRoundsItNames) {
  std::string why;
  const auto eval = *RecordPolicy::parse("eval", &why);
  const auto every = *RecordPolicy::parse("every:10", &why);
  const auto none = *RecordPolicy::parse("none", &why);
  EXPECT_TRUE(eval.wants(round_record(101, true, 100)));
  EXPECT_FALSE(eval.wants(round_record(7, false, 7)));
  EXPECT_TRUE(every.wants(round_record(20, false, 20)));
  EXPECT_FALSE(every.wants(round_record(21, false, 21)));
  EXPECT_TRUE(every.wants(round_record(101, true, 100))) << "every:K keeps the evaluation rounds too";
  EXPECT_FALSE(none.wants(round_record(101, true, 100)));
}

TEST_F(RecordingTest, EveryFieldOfACycleComesBack) {
  const std::string path = (dir_ / "recording.sqlite").string();
  std::string why;
  {
    Recorder rec(path, 0xABCDEFull, "[world]\nchasers = 2\n", 2, *RecordPolicy::parse("eval", &why));
    EXPECT_FALSE(rec.begin_round(round_record(1, false, 1))) << "eval does not take a training round";
    world::RoundRecord r = round_record(2, true, 1);
    ASSERT_TRUE(rec.begin_round(r));
    for (uint32_t cycle = 0; cycle < 2; ++cycle) {
      for (int32_t id : {bus::kEscapeeId, 1, 2}) {
        bus::Observation o = observation(2, cycle, id, 10.0 * (id + 2) + cycle);
        if (id == 1) {
          o.percept_count = 2;
          o.percepts[0] = bus::Percept{bus::kEscapeeId, bus::Role::kEscapee, bus::kFarField, 30.0, 0.5};
          o.percepts[1] = bus::Percept{2, bus::Role::kChaser, bus::kFarField | bus::kNearField, 8.0, -1.0};
        }
        o.round_over = cycle == 1;
        rec.on_observation(o);
      }
      for (int32_t id : {1, 2}) {
        bus::Action a;
        a.round = 2;
        a.cycle = cycle;
        a.robot_id = id;
        a.move = bus::Move::kTurnLeft;
        a.turn = 0.125 * id;
        a.trace.reward = -0.5 * id + cycle;
        a.trace.estimate_known = id == 1;
        a.trace.estimate_x = 123.5;
        a.trace.estimate_y = 234.25;
        a.trace.mate = 3 - id;
        a.trace.mate_forecast = id == 2;
        a.trace.mate_x = 11.0 * id;
        a.trace.mate_y = 22.0 * id;
        a.trace.reports = static_cast<uint16_t>(1u << (2 - id));
        a.trace.reports_lost = 0;
        rec.on_action(a);
      }
    }
    r.captured = true;
    r.captor = 1;
    r.cycles = 1;
    rec.end_round(r);
    rec.close();
  }
  EXPECT_FALSE(fs::exists(path + "-wal")) << "close folds the log back into one file";
  const Recording back(path);
  EXPECT_EQ(back.experiment_id(), 0xABCDEFull);
  EXPECT_EQ(back.config_text(), "[world]\nchasers = 2\n");
  EXPECT_EQ(back.policy(), "eval");
  ASSERT_EQ(back.rounds().size(), 1u);
  EXPECT_EQ(back.rounds()[0].round, 2u);
  EXPECT_TRUE(back.rounds()[0].evaluation);
  EXPECT_TRUE(back.rounds()[0].captured);
  const RecordedRound round = back.load(2);
  ASSERT_EQ(round.frames.size(), 2u);
  for (uint32_t cycle = 0; cycle < 2; ++cycle) {
    const RecordedCycle& f = round.frames[cycle];
    EXPECT_EQ(f.cycle, cycle);
    ASSERT_EQ(f.robots.size(), 3u);
    EXPECT_EQ(f.robots[0].id, bus::kEscapeeId) << "the escapee first, as the world orders them";
    EXPECT_FALSE(f.robots[0].acted) << "no escapee action was recorded";
    for (const RecordedRobot& r : f.robots) {
      EXPECT_EQ(r.pose.x, 10.0 * (r.id + 2) + cycle);
      EXPECT_EQ(r.pose.y, 2.0 * r.pose.x);
      EXPECT_EQ(r.pose.heading, 0.25 * cycle);
    }
    const RecordedRobot& one = f.robots[1];
    EXPECT_EQ(one.far_sees, bus::sight_bit(bus::kEscapeeId) | bus::sight_bit(2));
    EXPECT_EQ(one.near_sees, bus::sight_bit(2));
    ASSERT_TRUE(one.acted);
    EXPECT_EQ(one.move, bus::Move::kTurnLeft);
    EXPECT_EQ(one.trace.reward, -0.5 + cycle);
    EXPECT_TRUE(one.trace.estimate_known);
    EXPECT_EQ(one.trace.estimate_x, 123.5);
    EXPECT_EQ(one.trace.mate, 2);
    EXPECT_FALSE(one.trace.mate_forecast);
    EXPECT_EQ(one.trace.reports, 2);
    const RecordedRobot& two = f.robots[2];
    EXPECT_FALSE(two.trace.estimate_known) << "an unknown estimate is NULL, not (0, 0)";
    EXPECT_TRUE(two.trace.mate_forecast);
    EXPECT_EQ(two.trace.mate_y, 44.0);
  }
  EXPECT_THROW(back.load(1), std::runtime_error) << "round 1 was not recorded";
}

// Round 2 (an evaluation round) of two cycles, escapee and two chasers, observations only.
void record_small_round(Recorder& rec) {
  world::RoundRecord r = round_record(2, true, 1);
  ASSERT_TRUE(rec.begin_round(r));
  for (uint32_t cycle = 0; cycle < 2; ++cycle) {
    for (int32_t id : {bus::kEscapeeId, 1, 2}) {
      bus::Observation o = observation(2, cycle, id, 10.0 * (id + 2) + cycle);
      o.round_over = cycle == 1;
      rec.on_observation(o);
    }
  }
  r.cycles = 1;
  rec.end_round(r);
}

// A reader that has the recording open when the run ends (pursuit replay, sqlite3) does not fail
// the run: the write-ahead log stays beside the file, whole, and a later reader sees every round.
TEST_F(RecordingTest, AReaderHoldingTheFileAtTheEndLeavesItWholeInTwoFiles) {
  const std::string path = (dir_ / "recording.sqlite").string();
  std::string why;
  Recorder rec(path, 0xABCDEFull, "[world]\nchasers = 2\n", 2, *RecordPolicy::parse("all", &why));
  record_small_round(rec);
  sqlite3* reader = nullptr;
  ASSERT_EQ(sqlite3_open_v2(path.c_str(), &reader, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(reader, "BEGIN; SELECT count(*) FROM rounds;", nullptr, nullptr, nullptr), SQLITE_OK);
  EXPECT_NO_THROW(rec.close());
  EXPECT_TRUE(fs::exists(path + "-wal"));
  sqlite3_exec(reader, "COMMIT", nullptr, nullptr, nullptr);
  sqlite3_close(reader);
  const Recording back(path);
  ASSERT_EQ(back.rounds().size(), 1u);
  EXPECT_EQ(back.load(2).frames.size(), 2u);
}

// A round whose rows SQLite returns short (a damaged page it did not notice) is named as damaged,
// not replayed as a shorter round.
TEST_F(RecordingTest, ARoundMissingFramesIsDamaged) {
  const std::string path = (dir_ / "recording.sqlite").string();
  std::string why;
  {
    Recorder rec(path, 0xABCDEFull, "[world]\nchasers = 2\n", 2, *RecordPolicy::parse("all", &why));
    record_small_round(rec);
    rec.close();
  }
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(db, "DELETE FROM robots WHERE cycle = 1", nullptr, nullptr, nullptr), SQLITE_OK);
  sqlite3_close(db);
  const Recording back(path);
  try {
    back.load(2);
    ADD_FAILURE() << "a round with a frame missing was loaded";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), path + ": round 2 has 1 frames where its 1 cycles make 2 (the recording is damaged)");
  }
}

// A damaged recording's coordinates (1e300, 3e18, inf) are not drawn: converting them to pixels
// crashed the export, and a disc around one was scanned for ever.
TEST(RenderTest, CoordinatesBeyondAnyFrameAreNotDrawn) {
  ViewScene scene;
  scene.experiment_id = 7;
  scene.chasers = 3;
  scene.far_range = 200;
  scene.near_range = 50;
  scene.robot_radius = 6;
  ViewBoard board("test");
  board.join(scene);
  bus::WorldState st;
  st.experiment_id = 7;
  st.round = 1;
  st.robot_count = 4;
  const double far[] = {1e300, 3e18, -1e12, 300};
  for (int i = 0; i < 4; ++i) {
    st.robots[static_cast<std::size_t>(i)] = bus::RobotPose{i == 0 ? bus::kEscapeeId : i, bus::Pose{far[i], 300.0, 1e300}};
  }
  st.robots[3].pose.y = std::numeric_limits<double>::infinity();
  for (uint32_t cycle = 0; cycle < 3; ++cycle) {
    st.cycle = cycle;
    board.on_state(st);  // trails between far points too
  }
  const Frame f = draw_frame(board.snapshot(), 320);
  EXPECT_EQ(f.width, 320);
  EXPECT_EQ(f.pixels.size(), static_cast<std::size_t>(f.width) * f.height);
}

// An mp4 is whole when its top-level boxes tile the file and hold the index (moov) and the data
// (mdat): ffmpeg exits 0 after failing to write the index on a full disk.
TEST_F(RecordingTest, WholeMp4NeedsItsBoxesToTileTheFile) {
  auto box = [](const std::string& type, std::size_t payload) {
    std::string b(4, '\0');
    const std::size_t size = 8 + payload;
    for (int i = 0; i < 4; ++i) b[static_cast<std::size_t>(i)] = static_cast<char>((size >> (8 * (3 - i))) & 0xFF);
    return b + type + std::string(payload, 'x');
  };
  const fs::path mp4 = dir_ / "a.mp4";
  const std::string whole = box("ftyp", 8) + box("mdat", 100) + box("moov", 20);
  std::ofstream(mp4, std::ios::binary) << whole;
  EXPECT_TRUE(whole_mp4(mp4.string()));
  std::ofstream(mp4, std::ios::binary | std::ios::trunc) << box("ftyp", 8) + box("mdat", 100);  // no index
  EXPECT_FALSE(whole_mp4(mp4.string()));
  std::ofstream(mp4, std::ios::binary | std::ios::trunc) << whole.substr(0, whole.size() - 5);  // cut short
  EXPECT_FALSE(whole_mp4(mp4.string()));
  std::ofstream(mp4, std::ios::binary | std::ios::trunc) << "";
  EXPECT_FALSE(whole_mp4(mp4.string()));
  EXPECT_FALSE(whole_mp4((dir_ / "none.mp4").string()));
}

TEST_F(RecordingTest, ForeignAndMissingFilesAreRefusedByName) {
  const std::string missing = (dir_ / "nothing.sqlite").string();
  try {
    Recording r(missing);
    ADD_FAILURE() << "a missing file was opened";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(missing), std::string::npos) << e.what();
  }
  const std::string text = (dir_ / "notes.txt").string();
  std::ofstream(text) << "not a database\n";
  try {
    Recording r(text);
    ADD_FAILURE() << "a text file was read as a recording";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
  }
}

TEST_F(RecordingTest, ARecordedRunAgreesWithItsRoundsAndReplays) {
  ASSERT_EQ(recorded_run("all"), 0);
  const Recording rec((dir_ / "run" / "recording.sqlite").string());
  ASSERT_EQ(rec.rounds().size(), 6u);
  // rounds.csv: round,phase,captured,cycles,captor,...
  std::ifstream csv(dir_ / "run" / "rounds.csv");
  std::string line;
  std::getline(csv, line);
  for (const RecordedRoundInfo& info : rec.rounds()) {
    ASSERT_TRUE(std::getline(csv, line));
    std::stringstream fields(line);
    std::string round, phase, captured, cycles, captor;
    std::getline(fields, round, ',');
    std::getline(fields, phase, ',');
    std::getline(fields, captured, ',');
    std::getline(fields, cycles, ',');
    std::getline(fields, captor, ',');
    EXPECT_EQ(std::to_string(info.round), round);
    EXPECT_EQ(info.captured ? "1" : "0", captured) << line;
    EXPECT_EQ(std::to_string(info.cycles), cycles);
    const RecordedRound r = rec.load(info.round);
    EXPECT_EQ(r.frames.size(), info.cycles + 1u) << "cycles 0 .. the final observation";
    for (std::size_t f = 0; f < r.frames.size(); ++f) {
      ASSERT_EQ(r.frames[f].cycle, f);
      ASSERT_EQ(r.frames[f].robots.size(), 4u);
      for (const RecordedRobot& robot : r.frames[f].robots) {
        EXPECT_TRUE(robot.acted) << "without faults every robot answers every observation";
        if (robot.id > 0 && f + 1 < r.frames.size()) {
          EXPECT_EQ(robot.trace.reports, 0x7 & ~(1u << (robot.id - 1))) << "both teammates' reports there";
        }
      }
    }
  }

  ReplaySource replay((dir_ / "run" / "recording.sqlite").string(), std::nullopt);
  ViewSnapshot v = replay.snapshot();
  ASSERT_TRUE(v.replay);
  EXPECT_EQ(v.replay->round, rec.rounds()[0].round);
  EXPECT_EQ(v.replay->frame, 0u);
  EXPECT_FALSE(v.controllable);
  std::string why;
  EXPECT_FALSE(replay.send(bus::Control{}, &why)) << "a replay takes no run controls";
  const auto command = [&](ReplayCommand::Kind kind, uint32_t value = 0) {
    ReplayCommand c;
    c.kind = kind;
    c.value = value;
    return replay.replay(c, &why);
  };
  ASSERT_TRUE(command(ReplayCommand::Kind::kSeek, 40));
  v = replay.snapshot();
  EXPECT_EQ(v.replay->frame, 40u);
  ASSERT_TRUE(v.state);
  EXPECT_EQ(v.state->cycle, 40u);
  EXPECT_EQ(v.trails.size(), 4u);
  EXPECT_EQ(v.trails[0].size(), std::min<std::size_t>(41, ViewBoard::kTrailLength));
  // The frame shows the decisions taken at the cycle before: sights and traces of cycle 39.
  const RecordedRound first = rec.load(v.replay->round);
  for (int i = 0; i < v.state->robot_count; ++i) {
    const RecordedRobot& before = first.frames[39].robots[static_cast<std::size_t>(i)];
    EXPECT_EQ(v.state->robots[static_cast<std::size_t>(i)].pose.x, first.frames[40].robots[static_cast<std::size_t>(i)].pose.x);
    EXPECT_EQ(v.state->sees[static_cast<std::size_t>(i)], before.far_sees | before.near_sees);
    EXPECT_EQ(v.state->traces[static_cast<std::size_t>(i)].reward, before.trace.reward);
  }
  EXPECT_EQ(v.network.cycles_counted, 40u) << "the Network area counts the round up to the frame";
  // The Environment area: round 1 comes after no round; round 6 after five, with their captures.
  EXPECT_EQ(v.state->rounds_done, 0u);
  EXPECT_EQ(v.state->captures, 0u);
  EXPECT_EQ(v.state->escapee_strategy, static_cast<uint8_t>(bus::EscapeeStrategy::kBack));
  {
    ReplaySource last((dir_ / "run" / "recording.sqlite").string(), 6u);
    uint32_t captured_before = 0;
    for (const RecordedRoundInfo& info : rec.rounds()) captured_before += info.round < 6 && info.captured ? 1 : 0;
    const ViewSnapshot l = last.snapshot();
    ASSERT_TRUE(l.state);
    EXPECT_EQ(l.state->rounds_done, 5u);
    EXPECT_EQ(l.state->captures, captured_before);
    EXPECT_TRUE(l.replay->captures_known);
  }
  ASSERT_TRUE(command(ReplayCommand::Kind::kStep));
  EXPECT_EQ(replay.snapshot().replay->frame, 41u);
  ASSERT_TRUE(command(ReplayCommand::Kind::kBack));
  ASSERT_TRUE(command(ReplayCommand::Kind::kBack));
  EXPECT_EQ(replay.snapshot().replay->frame, 39u);
  ASSERT_TRUE(command(ReplayCommand::Kind::kSeek, 1000000));
  EXPECT_EQ(replay.snapshot().replay->frame, first.frames.size() - 1) << "a seek past the end holds at the end";
  EXPECT_FALSE(command(ReplayCommand::Kind::kRound, 999));
  EXPECT_NE(why.find("round 999 is not recorded"), std::string::npos) << why;
  const uint32_t last_round = rec.rounds().back().round;
  ASSERT_TRUE(command(ReplayCommand::Kind::kRound, last_round));
  EXPECT_EQ(replay.snapshot().replay->round, last_round);
  EXPECT_EQ(replay.snapshot().replay->frame, 0u);
  // Next capture: from the first round, the final frame of the first captured round.
  ASSERT_TRUE(command(ReplayCommand::Kind::kRound, rec.rounds()[0].round));
  const auto captured = std::find_if(rec.rounds().begin(), rec.rounds().end(), [](const RecordedRoundInfo& r) { return r.captured; });
  if (captured != rec.rounds().end()) {
    ASSERT_TRUE(command(ReplayCommand::Kind::kNextCapture)) << why;
    v = replay.snapshot();
    EXPECT_EQ(v.replay->round, captured->round);
    EXPECT_EQ(v.replay->frame, captured->cycles);
    ASSERT_TRUE(v.last_capture);
    EXPECT_EQ(v.last_capture->captor, captured->captor);
  }
}

// Captures so far are known from the run's rounds.csv, or from recorded rounds that are every
// training round before the shown one; without either the page said 0, now "unknown".
TEST_F(RecordingTest, ReplayCapturesAreUnknownWhenNothingSaysThem) {
  ASSERT_EQ(recorded_run("every:2"), 0);
  const std::string recording = (dir_ / "run" / "recording.sqlite").string();
  const Recording rec(recording);
  ASSERT_GE(rec.rounds().size(), 2u);
  const uint32_t later = rec.rounds().back().round;
  ASSERT_GT(later, 1u);
  {
    ReplaySource with_csv(recording, later);
    ASSERT_TRUE(with_csv.snapshot().replay->captures_known) << "rounds.csv is beside it";
  }
  fs::remove(dir_ / "run" / "rounds.csv");
  ReplaySource without(recording, later);
  const ViewSnapshot v = without.snapshot();
  ASSERT_TRUE(v.state && v.replay);
  EXPECT_EQ(v.state->rounds_done, later - 1);
  EXPECT_FALSE(v.replay->captures_known);
  const nlohmann::json j = nlohmann::json::parse(state_json(v));
  EXPECT_TRUE(j["captures"].is_null()) << j.dump();
  EXPECT_TRUE(j["rate"].is_null()) << j.dump();
  EXPECT_EQ(j["replay"]["captures_known"], false);
}

}  // namespace
}  // namespace pursuit::tools
