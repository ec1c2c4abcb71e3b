#include "agents/discretizer.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>

#include "agents/chaser_params.hpp"
#include "bus/geometry.hpp"

namespace pursuit::agents {
namespace {

using bus::deg;

StateFacts seen_at(double distance, double angle) {
  StateFacts f;
  f.target = TargetKnowledge::kSeen;
  f.target_distance = distance;
  f.target_angle = angle;
  f.wall_distance = 1000.0;
  return f;
}

TEST(DiscretizerTest, GridIsAFewThousandStates) {
  const Discretizer d(StateLayout::from(ChaserParams{}));
  EXPECT_EQ(d.state_count(), 3u * 3u * 8u * 2u * 4u * 2u * 3u);
  EXPECT_GE(d.state_count(), 1000u);
  EXPECT_LE(d.state_count(), 10000u);
}

TEST(DiscretizerTest, AngleSectorsAreCentredOnAhead) {
  EXPECT_EQ(angle_sector(0.0, 8), 0u);
  EXPECT_EQ(angle_sector(deg(22.0), 8), 0u);
  EXPECT_EQ(angle_sector(deg(-22.0), 8), 0u);
  EXPECT_EQ(angle_sector(deg(23.0), 8), 1u);   // left front
  EXPECT_EQ(angle_sector(deg(90.0), 8), 2u);   // left
  EXPECT_EQ(angle_sector(deg(180.0), 8), 4u);  // behind
  EXPECT_EQ(angle_sector(deg(-180.0), 8), 4u);
  EXPECT_EQ(angle_sector(deg(-90.0), 8), 6u);  // right
  EXPECT_EQ(angle_sector(deg(-23.0), 8), 7u);
  EXPECT_EQ(angle_sector(deg(40.0 + 360.0), 4), 0u);  // wrapped
  EXPECT_EQ(angle_sector(NAN, 8), 0u);
  EXPECT_EQ(angle_sector(1.0, 1), 0u);
}

TEST(DiscretizerTest, TargetDistanceBinsFollowEdges) {
  const Discretizer d(StateLayout::from(ChaserParams{}));
  const int k = static_cast<int>(Dim::kTargetDistance);
  EXPECT_EQ(d.bins(seen_at(39.9, 0.0))[k], 0u);
  EXPECT_EQ(d.bins(seen_at(40.0, 0.0))[k], 1u);
  EXPECT_EQ(d.bins(seen_at(119.9, 0.0))[k], 1u);
  EXPECT_EQ(d.bins(seen_at(120.0, 0.0))[k], 2u);
  EXPECT_EQ(d.bins(seen_at(NAN, 0.0))[k], 2u);
}

TEST(DiscretizerTest, UnknownTargetCollapsesDistanceAndAngle) {
  const Discretizer d(StateLayout::from(ChaserParams{}));
  StateFacts a = seen_at(10.0, deg(90.0));
  StateFacts b = seen_at(500.0, deg(-170.0));
  a.target = b.target = TargetKnowledge::kUnknown;
  EXPECT_EQ(d.index(a), d.index(b));
  b.target = TargetKnowledge::kReported;
  EXPECT_NE(d.index(a), d.index(b));
}

TEST(DiscretizerTest, WallBinsSayNearAheadOrBehind) {
  const Discretizer d(StateLayout::from(ChaserParams{}));
  const int k = static_cast<int>(Dim::kWall);
  StateFacts f = seen_at(50.0, 0.0);
  f.wall_distance = 100.0;
  EXPECT_EQ(d.bins(f)[k], 0u);
  f.wall_distance = 12.0;
  f.wall_angle = deg(80.0);
  EXPECT_EQ(d.bins(f)[k], 1u);
  f.wall_angle = deg(100.0);
  EXPECT_EQ(d.bins(f)[k], 2u);
}

TEST(DiscretizerTest, MateHeadingTowardTargetOrNot) {
  const Discretizer d(StateLayout::from(ChaserParams{}));
  const int k = static_cast<int>(Dim::kMateHeading);
  StateFacts f = seen_at(50.0, 0.0);
  f.mate_known = true;
  f.mate_distance = 30.0;
  f.mate_angle = deg(90.0);
  f.mate_heading_known = true;
  f.mate_heading_offset = deg(30.0);
  EXPECT_EQ(d.bins(f)[k], 0u);
  f.mate_heading_offset = deg(150.0);
  EXPECT_EQ(d.bins(f)[k], 1u);
  f.mate_heading_known = false;
  f.mate_heading_offset = 0.0;
  EXPECT_EQ(d.bins(f)[k], 1u);
  EXPECT_EQ(d.bins(f)[static_cast<int>(Dim::kMateDistance)], 0u);
  EXPECT_EQ(d.bins(f)[static_cast<int>(Dim::kMateAngle)], 1u);
  f.mate_known = false;
  EXPECT_EQ(d.bins(f)[static_cast<int>(Dim::kMateDistance)], 1u);
}

TEST(DiscretizerTest, IndexIsMixedRadixAndCoversTheGrid) {
  const Discretizer d(StateLayout::from(ChaserParams{}));
  std::set<uint32_t> seen;
  const TargetKnowledge kinds[] = {TargetKnowledge::kSeen, TargetKnowledge::kReported,
                                   TargetKnowledge::kUnknown};
  for (TargetKnowledge t : kinds) {
    for (double dist : {10.0, 60.0, 300.0}) {
      for (int s = 0; s < 8; ++s) {
        for (bool mate_near : {true, false}) {
          for (int ms = 0; ms < 4; ++ms) {
            for (bool toward : {true, false}) {
              for (double wall : {5.0, -5.0, 0.0}) {
                StateFacts f;
                f.target = t;
                f.target_distance = dist;
                f.target_angle = deg(45.0 * s);
                f.mate_known = true;
                f.mate_distance = mate_near ? 10.0 : 100.0;
                f.mate_angle = deg(90.0 * ms);
                f.mate_heading_known = true;
                f.mate_heading_offset = toward ? 0.0 : bus::kPi;
                f.wall_distance = wall == 0.0 ? 500.0 : 10.0;
                f.wall_angle = wall > 0.0 ? 0.0 : bus::kPi;
                const uint32_t i = d.index(f);
                ASSERT_LT(i, d.state_count());
                seen.insert(i);
              }
            }
          }
        }
      }
    }
  }
  // Every state with a known escapee is reachable; unknown collapses its 24 distance x angle cells.
  EXPECT_EQ(seen.size(), d.state_count() - d.state_count() / 3 + d.state_count() / 3 / 24);
  // Mixed radix: the last dimension (wall) varies fastest.
  StateFacts f = seen_at(10.0, 0.0);
  const uint32_t base = d.index(f);
  f.wall_distance = 10.0;
  f.wall_angle = 0.0;
  EXPECT_EQ(d.index(f), base + 1);
}

TEST(DiscretizerTest, SignatureChangesWithLayoutAndActions) {
  const ChaserParams p;
  const uint64_t base = Discretizer(StateLayout::from(p)).signature(9);
  EXPECT_EQ(base, Discretizer(StateLayout::from(p)).signature(9));
  EXPECT_NE(base, Discretizer(StateLayout::from(p)).signature(7));
  ChaserParams q = p;
  q.target_near = 41.0;
  EXPECT_NE(base, Discretizer(StateLayout::from(q)).signature(9));
  q = p;
  q.target_sectors = 6;
  EXPECT_NE(base, Discretizer(StateLayout::from(q)).signature(9));
  q = p;
  q.wall_near = 20.0;
  EXPECT_NE(base, Discretizer(StateLayout::from(q)).signature(9));
  q = p;
  q.mate_sectors = 8;
  EXPECT_NE(base, Discretizer(StateLayout::from(q)).signature(9));
}

// Collects the keys ChaserParams::visit lists, so that no Table 1 row lacks its key.
struct KeyCollector {
  std::set<std::string> keys;
  template <class T, class L>
  void operator()(const char* key, T&, const char*, L, L) {
    keys.insert(key);
  }
  template <class T>
  void operator()(const char* key, T&, const char*) {
    keys.insert(key);
  }
};

TEST(DiscretizerTest, OptionalFeaturesKeepTheOriginalGridWhenOff) {
  const ChaserParams off;
  const Discretizer base(StateLayout::from(off));
  EXPECT_EQ(base.state_count(), 3456u);
  // The original grid's signatures, as computed before the optional features existed (commit
  // d1219ed): Q-table files written then still load.
  EXPECT_EQ(base.signature(9), 0xae80a0e0a744b6ffULL);
  EXPECT_EQ(base.signature(7), 0xfcc9be620e2ea931ULL);
  ChaserParams on = off;
  on.state_spread = true;
  on.state_mate_speed = true;
  on.state_escapee_wall = true;
  const Discretizer more(StateLayout::from(on));
  EXPECT_EQ(more.state_count(), 3456u * 3u * 2u * 3u);
  EXPECT_NE(more.signature(9), base.signature(9));
  // Turning a feature on changes the signature; the same layout keeps it.
  ChaserParams spread = off;
  spread.state_spread = true;
  EXPECT_NE(Discretizer(StateLayout::from(spread)).signature(9), base.signature(9));
  EXPECT_EQ(Discretizer(StateLayout::from(spread)).signature(9),
            Discretizer(StateLayout::from(spread)).signature(9));
}

TEST(DiscretizerTest, OptionalFeatureBins) {
  ChaserParams p;
  p.state_spread = true;
  p.state_mate_speed = true;
  p.state_escapee_wall = true;
  p.escapee_wall_near = 60.0;
  const Discretizer d(StateLayout::from(p));
  StateFacts f = seen_at(100.0, 0.0);
  f.slot_known = true;
  f.slot_offset = deg(10.0);
  EXPECT_EQ(d.bins(f)[static_cast<int>(Dim::kSpread)], 0u);  // on its slot
  f.slot_offset = deg(50.0);
  EXPECT_EQ(d.bins(f)[static_cast<int>(Dim::kSpread)], 1u);  // slot counter-clockwise
  f.slot_offset = deg(-50.0);
  EXPECT_EQ(d.bins(f)[static_cast<int>(Dim::kSpread)], 2u);
  f.mate_known = true;
  f.mate_speed_known = true;
  f.mate_speed = 5.0;
  EXPECT_EQ(d.bins(f)[static_cast<int>(Dim::kMateSpeed)], 0u);  // moving
  f.mate_speed = 0.0;
  EXPECT_EQ(d.bins(f)[static_cast<int>(Dim::kMateSpeed)], 1u);
  f.target_position_known = true;
  f.target_position = {300.0, 300.0};
  EXPECT_EQ(d.bins(f)[static_cast<int>(Dim::kEscapeeWall)], 0u);  // free
  f.target_position = {30.0, 300.0};
  EXPECT_EQ(d.bins(f)[static_cast<int>(Dim::kEscapeeWall)], 1u);  // near the left wall
  f.target_position = {580.0, 20.0};
  EXPECT_EQ(d.bins(f)[static_cast<int>(Dim::kEscapeeWall)], 2u);  // in a corner
  f.target = TargetKnowledge::kUnknown;
  EXPECT_EQ(d.bins(f)[static_cast<int>(Dim::kEscapeeWall)], 0u);
}

TEST(DiscretizerTest, PositionCellsCutTheArena) {
  ChaserParams p;
  p.state_position = 3;
  p.arena_width = 600.0;
  p.arena_height = 300.0;
  const Discretizer d(StateLayout::from(p));
  EXPECT_EQ(d.state_count(), 3456u * 9u);
  StateFacts f = seen_at(100.0, 0.0);
  f.own_position = {599.0, 10.0};
  EXPECT_EQ(d.bins(f)[static_cast<int>(Dim::kPositionX)], 2u);
  EXPECT_EQ(d.bins(f)[static_cast<int>(Dim::kPositionY)], 0u);
  f.own_position = {250.0, 150.0};
  EXPECT_EQ(d.bins(f)[static_cast<int>(Dim::kPositionX)], 1u);
  EXPECT_EQ(d.bins(f)[static_cast<int>(Dim::kPositionY)], 1u);
  f.own_position = {-5.0, 1e9};  // outside (never, but clamped)
  EXPECT_EQ(d.bins(f)[static_cast<int>(Dim::kPositionX)], 0u);
  EXPECT_EQ(d.bins(f)[static_cast<int>(Dim::kPositionY)], 2u);
  EXPECT_NE(d.signature(9), Discretizer(StateLayout::from(ChaserParams{})).signature(9));
}

TEST(ChaserParamsTest, VisitListsEveryRewardAndCooperationKey) {
  ChaserParams p;
  KeyCollector c;
  p.visit(c);
  for (const char* key : {"learning_rate",
                          "discount",
                          "exploration",
                          "q_init_scale",
                          "advanced",
                          "macro_length",
                          "save_every",
                          "hit_wall",
                          "hit_wall_repeated",
                          "wall_freed",
                          "hit_teammate",
                          "hit_teammate_repeated",
                          "teammate_freed",
                          "lost_target",
                          "found_target",
                          "closer",
                          "seize",
                          "team_victory",
                          "use_formation",
                          "formation_weight",
                          "peer_deadline_ms"}) {
    EXPECT_EQ(c.keys.count(key), 1u) << key;
  }
}

TEST(ChaserParamsTest, DefaultsAreThePapersAndCheckPasses) {
  const ChaserParams p;
  EXPECT_EQ(p.check(), "");
  EXPECT_DOUBLE_EQ(p.learning_rate, 0.1);
  EXPECT_DOUBLE_EQ(p.discount, 0.9);
  EXPECT_DOUBLE_EQ(p.hit_wall, -0.3);
  EXPECT_DOUBLE_EQ(p.seize, 3.0);
  EXPECT_EQ(p.exploration_kind(), Exploration::kSoftmax);
}

TEST(ChaserParamsTest, CheckNamesTheBadKey) {
  ChaserParams p;
  p.exploration = "greedy";
  EXPECT_NE(p.check().find("chaser.exploration"), std::string::npos);
  p = ChaserParams{};
  p.target_near = 200.0;
  EXPECT_NE(p.check().find("chaser.target_near"), std::string::npos);
}

// State features multiply: a table past 2^27 values (1 GiB) is refused up front, naming the
// features, rather than failing to allocate when the chasers start; the largest under it is fine.
TEST(ChaserParamsTest, ATableTooLargeToHoldIsRefusedNamingTheFeatures) {
  ChaserParams p;
  p.target_sectors = 64;
  p.mate_sectors = 64;
  p.state_position = 16;
  p.state_spread = p.state_mate_speed = p.state_escapee_wall = true;
  const std::string err = p.check();
  EXPECT_NE(err.find("2038431744 states"), std::string::npos) << err;
  EXPECT_NE(err.find("at most 134217728"), std::string::npos) << err;
  p.state_position = 1;  // 7,962,624 states x 9 actions: under the limit
  EXPECT_EQ(p.check(), "");
}

}  // namespace
}  // namespace pursuit::agents
