// The permissions `pursuit security init` signs: who may write and read which topic.

#include "tools/security_init.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "bus/dds/security_options.hpp"

namespace pursuit::tools {
namespace {

bool has(const std::vector<std::string>& topics, const std::string& t) {
  return std::find(topics.begin(), topics.end(), t) != topics.end();
}

TEST(SecurityInitTest, ChaserWritesOnlyItsOwnReportActionAndStatus) {
  const TopicGrant g = topic_grant("chaser2", 3);
  EXPECT_EQ(g.publish, (std::vector<std::string>{"pursuit/report/2", "pursuit/action/2", "pursuit/status"}));
  EXPECT_TRUE(has(g.subscribe, "pursuit/obs/2"));
  EXPECT_FALSE(has(g.subscribe, "pursuit/obs/1"));
  EXPECT_TRUE(has(g.subscribe, "pursuit/report/1"));
  EXPECT_TRUE(has(g.subscribe, "pursuit/report/3"));
  EXPECT_FALSE(has(g.subscribe, "pursuit/report/2"));
  EXPECT_TRUE(has(g.subscribe, "pursuit/control"));
}

TEST(SecurityInitTest, WorldWritesEveryObservationAndReadsEveryAction) {
  const TopicGrant g = topic_grant("world", 2);
  for (const char* t : {"pursuit/obs/-1", "pursuit/obs/1", "pursuit/obs/2", "pursuit/experiment", "pursuit/state",
                        "pursuit/round", "pursuit/control"}) {
    EXPECT_TRUE(has(g.publish, t)) << t;
  }
  for (const char* t : {"pursuit/action/-1", "pursuit/action/1", "pursuit/action/2", "pursuit/status"}) {
    EXPECT_TRUE(has(g.subscribe, t)) << t;
  }
  EXPECT_FALSE(has(g.publish, "pursuit/obs/3"));
  EXPECT_FALSE(has(g.publish, "pursuit/report/1"));
}

TEST(SecurityInitTest, ToolsSteerAndWatchButNeverAct) {
  const TopicGrant g = topic_grant("tool", 3);
  EXPECT_EQ(g.publish, (std::vector<std::string>{"pursuit/control", "pursuit/human"}));
  EXPECT_TRUE(has(g.subscribe, "pursuit/state"));
  EXPECT_TRUE(topic_grant("chaser4", 3).publish.empty()) << "no grant beyond --robots";
}

TEST(SecurityInitTest, PermissionsNameTheCertificateSubjectAndDenyTheRest) {
  const std::string xml = permissions_xml("chaser1", 2, "2026-01-01T00:00:00", "2027-01-01T00:00:00");
  EXPECT_NE(xml.find("<subject_name>CN=chaser1</subject_name>"), std::string::npos) << xml;
  EXPECT_NE(xml.find("<not_before>2026-01-01T00:00:00</not_before>"), std::string::npos);
  EXPECT_NE(xml.find("<default>DENY</default>"), std::string::npos);
  EXPECT_NE(xml.find("<topic>pursuit/report/1</topic>"), std::string::npos);
  EXPECT_EQ(xml.find("<topic>pursuit/action/2</topic>"), std::string::npos);
  EXPECT_NE(governance_xml().find("<allow_unauthenticated_participants>false"), std::string::npos);
}

TEST(SecurityInitTest, IdentitiesFollowRobotIds) {
  EXPECT_EQ(bus::security_identity(0), "world");
  EXPECT_EQ(bus::security_identity(-1), "escapee");
  EXPECT_EQ(bus::security_identity(3), "chaser3");
  EXPECT_EQ(bus::security_identity(1002), "tool");
  EXPECT_EQ(bus::security_identity(500), "");
  EXPECT_EQ(security_identities(2), (std::vector<std::string>{"world", "escapee", "chaser1", "chaser2", "tool"}));
}

TEST(SecurityInitTest, MissingFolderIsNamed) {
  const std::string bad = bus::check_security_files("/nonexistent/sec", "world");
  EXPECT_NE(bad.find("/nonexistent/sec is not a folder"), std::string::npos) << bad;
}

}  // namespace
}  // namespace pursuit::tools
