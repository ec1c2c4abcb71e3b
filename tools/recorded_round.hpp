#pragma once
// A recorded round's outline: what the recording's round list (tools/recording.hpp) and the
// replay's page (tools/state_source.hpp) both show of it. Its own header, so that the web view's
// types need neither SQLite nor the world.

#include <cstdint>

namespace pursuit::tools {

/// One recorded round, as rounds.csv has it.
struct RecordedRoundInfo {
  uint32_t round = 0;
  uint32_t training_round = 0;
  bool evaluation = false;
  bool captured = false;
  int32_t captor = 0;
  uint32_t cycles = 0;
};

}  // namespace pursuit::tools
