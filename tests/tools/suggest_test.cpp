// "Did you mean": typos of known words are suggested, unrelated words are not.

#include <gtest/gtest.h>

#include "tools/config.hpp"
#include "tools/suggest.hpp"

namespace pursuit::tools {
namespace {

TEST(SuggestTest, NamesTheNearestKnownWordForATypo) {
  const std::vector<std::string> commands{"run", "sweep", "bench", "ctl", "human", "view", "replay", "config"};
  EXPECT_EQ(nearest_word("rn", commands), "run");
  EXPECT_EQ(nearest_word("sweeep", commands), "sweep");
  EXPECT_EQ(nearest_word("raplay", commands), "replay");
  EXPECT_EQ(nearest_word("veiw", commands), "view") << "a swap of neighbours is one edit";
  EXPECT_EQ(nearest_word("--rouds", {"--rounds", "--seed", "--record"}), "--rounds");
  EXPECT_EQ(nearest_word("banana", commands), "") << "nothing is near enough";
  EXPECT_EQ(nearest_word("run", commands), "") << "a known word needs no suggestion";
  EXPECT_EQ(did_you_mean("chaser.advancd", {"chaser.advanced", "chaser.alpha"}), " (did you mean chaser.advanced?)");
}

TEST(SuggestTest, ConfigErrorsSuggestTheKeyOrSection) {
  try {
    parse_config("[chaser]\nadvancd = true\n", "exp.toml");
    ADD_FAILURE() << "a mistyped key was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("unknown key chaser.advancd (did you mean chaser.advanced?)"), std::string::npos)
        << e.what();
  }
  try {
    parse_config("[wrold]\nchasers = 3\n", "exp.toml");
    ADD_FAILURE() << "a mistyped section was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("unknown section [wrold] (did you mean world?)"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace pursuit::tools
