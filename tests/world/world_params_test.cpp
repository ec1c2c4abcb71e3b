#include "world/world_params.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <map>
#include <string>

namespace pursuit::world {
namespace {

TEST(WorldParamsTest, DefaultsAreValid) { EXPECT_EQ(WorldParams{}.check(), ""); }

// A visitor like the config parser's: records every key once.
struct KeyRecorder {
  std::map<std::string, int> keys;
  template <class T, class... Rest>
  void operator()(const char* key, T&, const char* help, Rest...) {
    keys[key]++;
    EXPECT_NE(std::string(help), "") << key;
  }
};

TEST(WorldParamsTest, VisitListsEveryKeyOnce) {
  WorldParams p;
  KeyRecorder rec;
  p.visit(rec);
  EXPECT_EQ(rec.keys.size(), 17u);
  for (const auto& [key, n] : rec.keys) EXPECT_EQ(n, 1) << key;
  for (const char* key : {"arena_width", "arena_height", "obstacles", "chasers", "robot_radius",
                          "chaser_speed", "escapee_speed", "chaser_turn_step",
                          "chaser_backward_speed", "escapee_max_turn", "far_range",
                          "far_half_angle", "near_range", "capture_distance", "max_cycles",
                          "min_start_separation", "escapee_backward_speed"}) {
    EXPECT_EQ(rec.keys.count(key), 1u) << key;
  }
}

// check() must fail and its message must name `key`.
void expect_error_names(const WorldParams& p, const std::string& key) {
  const std::string err = p.check();
  EXPECT_NE(err, "") << "expected an error naming " << key;
  EXPECT_NE(err.find("world." + key), std::string::npos) << err;
}

TEST(WorldParamsTest, NegativeRadiusNamesKey) {
  WorldParams p;
  p.robot_radius = -1.0;
  expect_error_names(p, "robot_radius");
}

TEST(WorldParamsTest, NanSpeedNamesKey) {
  WorldParams p;
  p.chaser_speed = std::numeric_limits<double>::quiet_NaN();
  expect_error_names(p, "chaser_speed");
}

TEST(WorldParamsTest, ArenaSmallerThanRobotNamesKey) {
  WorldParams p;
  p.arena_width = 15.0;
  expect_error_names(p, "arena_width");
}

TEST(WorldParamsTest, FarRangeBelowNearRangeNamesBothKeys) {
  WorldParams p;
  p.far_range = 40.0;
  expect_error_names(p, "far_range");
  expect_error_names(p, "near_range");
}

TEST(WorldParamsTest, TooManyChasersNamesKey) {
  WorldParams p;
  p.chasers = bus::kMaxChasers + 1;
  expect_error_names(p, "chasers");
  p.chasers = 0;
  expect_error_names(p, "chasers");
}

TEST(WorldParamsTest, CaptureDistanceBelowDiameterNamesKey) {
  WorldParams p;
  p.capture_distance = 15.0;
  expect_error_names(p, "capture_distance");
}

TEST(WorldParamsTest, StartSeparationNotAboveCaptureNamesKey) {
  WorldParams p;
  p.min_start_separation = 25.0;
  expect_error_names(p, "min_start_separation");
}

TEST(WorldParamsTest, ObstacleOutsideArenaNamesIt) {
  WorldParams p;
  p.obstacles = {{100, 100, 50, 50}, {580, 100, 50, 50}};
  const std::string err = p.check();
  EXPECT_NE(err.find("world.obstacles[1]"), std::string::npos) << err;
}

TEST(WorldParamsTest, EmptyObstacleNamesIt) {
  WorldParams p;
  p.obstacles = {{100, 100, 0, 50}};
  EXPECT_NE(p.check().find("world.obstacles[0]"), std::string::npos) << p.check();
}

TEST(WorldParamsTest, TurnStepAbovePiNamesKey) {
  WorldParams p;
  p.chaser_turn_step = 4.0;
  expect_error_names(p, "chaser_turn_step");
}

TEST(WorldParamsTest, ZeroMaxCyclesNamesKey) {
  WorldParams p;
  p.max_cycles = 0;
  expect_error_names(p, "max_cycles");
}

}  // namespace
}  // namespace pursuit::world
