// DdsBus's watch without Fast DDS: which per-robot topics a participant's lapse takes down and
// brings back (bus/dds/watch_map.hpp).

#include "bus/dds/watch_map.hpp"

#include <gtest/gtest.h>

namespace pursuit::bus {
namespace {

ParticipantPrefix participant(uint8_t n) {
  ParticipantPrefix p{};
  p[0] = 0x01;
  p[11] = n;
  return p;
}

bool same(const Liveliness& a, const Liveliness& b) {
  return a.topic == b.topic && a.robot_id == b.robot_id && a.alive == b.alive;
}

constexpr int64_t kHold = 400;  // the map's hold, in its clock's units

// A lapse of `who` at `t`, held and then due: what it takes down.
std::vector<Liveliness> lapse(WatchMap& map, const ParticipantPrefix& who, int64_t t) {
  EXPECT_TRUE(map.note(who, false, t).empty()) << "a lapse is held before it counts";
  EXPECT_TRUE(map.due(t + kHold - 1).empty()) << "held until the hold is over";
  return map.due(t + kHold);
}

// A world's view: the actions of chasers 1 and 2, written by two participants.
struct WorldView : ::testing::Test {
  WatchMap map{kHold};
  int one = map.add(Topic::kAction, 1);
  int two = map.add(Topic::kAction, 2);
  ParticipantPrefix chaser1 = participant(1);
  ParticipantPrefix chaser2 = participant(2);
  void SetUp() override {
    EXPECT_FALSE(map.sample(one, chaser1));
    EXPECT_FALSE(map.sample(two, chaser2));
  }
};

TEST_F(WorldView, ALapseTakesDownOnlyTheTopicsItsParticipantWroteLast) {
  const std::vector<Liveliness> down = lapse(map, chaser2, 1000);
  ASSERT_EQ(down.size(), 1u);
  EXPECT_TRUE(same(down[0], Liveliness{Topic::kAction, 2, false}));
  EXPECT_TRUE(map.due(5000).empty()) << "reported once";
}

TEST_F(WorldView, ALapseIsReportedOnceAndItsReturnOnce) {
  EXPECT_EQ(lapse(map, chaser1, 1000).size(), 1u);
  EXPECT_TRUE(lapse(map, chaser1, 2000).empty()) << "a second lapse of a lost topic says nothing";
  const std::vector<Liveliness> up = map.note(chaser1, true, 3000);
  ASSERT_EQ(up.size(), 1u);
  EXPECT_TRUE(same(up[0], Liveliness{Topic::kAction, 1, true}));
  EXPECT_TRUE(map.note(chaser1, true, 3001).empty()) << "liveliness back on a live topic says nothing";
}

TEST_F(WorldView, ALapseThatComesBackWithinTheHoldIsThisProcesssOwnStall) {
  // Resumed after a freeze: every peer's timer ran out, then its waiting heartbeats came in.
  EXPECT_TRUE(map.note(chaser1, false, 1000).empty());
  EXPECT_TRUE(map.note(chaser2, false, 1000).empty());
  EXPECT_TRUE(map.note(chaser1, true, 1004).empty()) << "its return within the hold cancels the lapse";
  const std::vector<Liveliness> down = map.due(1000 + kHold);
  ASSERT_EQ(down.size(), 1u) << "chaser 2 sent nothing: its lapse stands";
  EXPECT_TRUE(same(down[0], Liveliness{Topic::kAction, 2, false}));
}

TEST_F(WorldView, ASampleFromAnotherParticipantBringsALostTopicBack) {
  ASSERT_EQ(lapse(map, chaser1, 1000).size(), 1u);
  EXPECT_FALSE(map.sample(one, chaser1)) << "a late sample of the lapsed participant is not its return";
  const std::optional<Liveliness> back = map.sample(one, participant(9));  // chaser 1 restarted
  ASSERT_TRUE(back);
  EXPECT_TRUE(same(*back, Liveliness{Topic::kAction, 1, true}));
  EXPECT_FALSE(map.sample(one, participant(9)));
  // The old participant's later return or lapse is not this topic's any more.
  EXPECT_TRUE(map.note(chaser1, true, 2000).empty());
  EXPECT_TRUE(lapse(map, chaser1, 3000).empty());
}

TEST_F(WorldView, ALapseOfAnEarlierWriterTakesTheTopicDownThoughAnotherWritesItNow) {
  // Chaser 1 died unseen by discovery; its restart already writes chaser 1's actions, and the
  // world refused it while the dead one seemed alive. The loss lets the world trust the restart.
  const ParticipantPrefix restart = participant(9);
  EXPECT_FALSE(map.sample(one, restart));
  const std::vector<Liveliness> down = lapse(map, chaser1, 1000);
  ASSERT_EQ(down.size(), 1u);
  EXPECT_TRUE(same(down[0], Liveliness{Topic::kAction, 1, false}));
  const std::optional<Liveliness> back = map.sample(one, restart);
  ASSERT_TRUE(back) << "the restart's next sample brings the topic back";
  EXPECT_TRUE(same(*back, Liveliness{Topic::kAction, 1, true}));
  EXPECT_TRUE(lapse(map, chaser1, 3000).empty()) << "the dead one is no writer of the topic any more";
  EXPECT_EQ(lapse(map, restart, 5000).size(), 1u) << "the restart's own lapse is a loss";
}

TEST_F(WorldView, AnotherMatchedWriterBringsALostTopicBackBeforeItSendsAnything) {
  // The world holds the run while chaser 1 is lost and sends its restart nothing to answer: the
  // restart's matched writer is all there is to go by.
  EXPECT_FALSE(map.matched(one, 2)) << "a live topic is not brought back";
  ASSERT_EQ(lapse(map, chaser1, 1000).size(), 1u);
  EXPECT_FALSE(map.matched(one, 1)) << "the one matched writer is the lapsed one, which discovery keeps";
  const std::optional<Liveliness> back = map.matched(one, 2);
  ASSERT_TRUE(back);
  EXPECT_TRUE(same(*back, Liveliness{Topic::kAction, 1, true}));
  EXPECT_FALSE(map.matched(one, 2)) << "once";
  EXPECT_TRUE(lapse(map, chaser1, 3000).empty()) << "the dead one is no writer of the topic any more";
}

TEST_F(WorldView, AWriterDiscoveryRemovesIsTakenForALapsedOneFirst) {
  ASSERT_EQ(lapse(map, chaser1, 1000).size(), 1u);
  map.removed(one, 1);  // discovery dropped the dead one's writer after all
  const std::optional<Liveliness> back = map.matched(one, 1);
  ASSERT_TRUE(back) << "the one matched writer left is another (a restart)";
  EXPECT_TRUE(same(*back, Liveliness{Topic::kAction, 1, true}));
}

TEST(WatchMapTest, ATopicRemembersItsLatestWritersEachOnce) {
  WatchMap map{kHold};
  const int obs = map.add(Topic::kObservation, 3);
  for (uint8_t n = 1; n <= 6; ++n) map.sample(obs, participant(n));
  map.sample(obs, participant(5));  // again: no second place
  EXPECT_TRUE(lapse(map, participant(1), 1000).empty()) << "the oldest of six went out of a list of four";
  EXPECT_TRUE(lapse(map, participant(2), 2000).empty());
  EXPECT_EQ(lapse(map, participant(3), 3000).size(), 1u) << "the oldest of the four kept";
}

TEST_F(WorldView, AParticipantThatWroteNothingHereTakesNothingDown) {
  EXPECT_TRUE(lapse(map, participant(7), 1000).empty());  // another experiment's world
  EXPECT_TRUE(map.note(participant(7), true, 2000).empty());
}

TEST(WatchMapTest, ATopicWithNoSampleYetIsNobodys) {
  WatchMap map{kHold};
  map.add(Topic::kObservation, 3);
  ParticipantPrefix zero{};  // what an unwritten entry holds
  EXPECT_TRUE(lapse(map, zero, 1000).empty());
}

TEST(WatchMapTest, ARobotLosesEveryTopicItsWorldWrote) {
  // A chaser's view: its observations (the world) and a teammate's reports.
  WatchMap map{kHold};
  const int obs = map.add(Topic::kObservation, 3);
  const int report = map.add(Topic::kReport, 1);
  const ParticipantPrefix world = participant(0);
  map.sample(obs, world);
  map.sample(report, participant(1));
  const std::vector<Liveliness> down = lapse(map, world, 1000);
  ASSERT_EQ(down.size(), 1u);
  EXPECT_TRUE(same(down[0], Liveliness{Topic::kObservation, 3, false}));
}

}  // namespace
}  // namespace pursuit::bus
