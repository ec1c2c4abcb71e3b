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

// A world's view: the actions of chasers 1 and 2, written by two participants.
struct WorldView : ::testing::Test {
  WatchMap map;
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
  const std::vector<Liveliness> down = map.change(chaser2, false);
  ASSERT_EQ(down.size(), 1u);
  EXPECT_TRUE(same(down[0], Liveliness{Topic::kAction, 2, false}));
}

TEST_F(WorldView, ALapseIsReportedOnceAndItsReturnOnce) {
  EXPECT_EQ(map.change(chaser1, false).size(), 1u);
  EXPECT_TRUE(map.change(chaser1, false).empty()) << "a second lapse of a lost topic says nothing";
  const std::vector<Liveliness> up = map.change(chaser1, true);
  ASSERT_EQ(up.size(), 1u);
  EXPECT_TRUE(same(up[0], Liveliness{Topic::kAction, 1, true}));
  EXPECT_TRUE(map.change(chaser1, true).empty()) << "liveliness back on a live topic says nothing";
}

TEST_F(WorldView, ASampleFromAnotherParticipantBringsALostTopicBack) {
  ASSERT_EQ(map.change(chaser1, false).size(), 1u);
  EXPECT_FALSE(map.sample(one, chaser1)) << "a late sample of the lapsed participant is not its return";
  const std::optional<Liveliness> back = map.sample(one, participant(9));  // chaser 1 restarted
  ASSERT_TRUE(back);
  EXPECT_TRUE(same(*back, Liveliness{Topic::kAction, 1, true}));
  EXPECT_FALSE(map.sample(one, participant(9)));
  // The old participant's later return is not this topic's any more.
  EXPECT_TRUE(map.change(chaser1, true).empty());
  EXPECT_TRUE(map.change(chaser1, false).empty());
}

TEST_F(WorldView, AParticipantThatWroteNothingHereTakesNothingDown) {
  EXPECT_TRUE(map.change(participant(7), false).empty());  // another experiment's world, a tool
  EXPECT_TRUE(map.change(participant(7), true).empty());
}

TEST(WatchMapTest, ATopicWithNoSampleYetIsNobodys) {
  WatchMap map;
  map.add(Topic::kObservation, 3);
  ParticipantPrefix zero{};  // what an unwritten entry holds
  EXPECT_TRUE(map.change(zero, false).empty());
}

TEST(WatchMapTest, ARobotLosesEveryTopicItsWorldWrote) {
  // A chaser's view: its observations (the world) and a teammate's reports.
  WatchMap map;
  const int obs = map.add(Topic::kObservation, 3);
  const int report = map.add(Topic::kReport, 1);
  const ParticipantPrefix world = participant(0);
  map.sample(obs, world);
  map.sample(report, participant(1));
  const std::vector<Liveliness> down = map.change(world, false);
  ASSERT_EQ(down.size(), 1u);
  EXPECT_TRUE(same(down[0], Liveliness{Topic::kObservation, 3, false}));
}

}  // namespace
}  // namespace pursuit::bus
