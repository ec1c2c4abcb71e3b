// Fuzz target: a Q-table file. Input: one flag byte, then the file's bytes. Flag bit 0 rewrites the
// header's checksum to match (else nearly every input would stop at the checksum), bit 1 makes the
// expected shape the header's own (else a fixed small chaser's), so both the checks and the load
// behind them are reached. A load either fails with a one-line error naming the file, leaving the
// table unchanged, or gives a table of the expected shape with finite values.

#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

#include "agents/q_table_file.hpp"
#include "tests/fuzz/fuzz_check.hpp"

namespace {

uint64_t get_u64(const unsigned char* p) {
  uint64_t v = 0;
  for (int i = 7; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}
uint32_t get_u32(const unsigned char* p) {
  return static_cast<uint32_t>(p[0]) | static_cast<uint32_t>(p[1]) << 8 |
         static_cast<uint32_t>(p[2]) << 16 | static_cast<uint32_t>(p[3]) << 24;
}
void put_u64(unsigned char* p, uint64_t v) {
  for (int i = 0; i < 8; ++i) p[i] = static_cast<unsigned char>(v >> (8 * i));
}
// The file format's checksum (agents/q_table_file.hpp): FNV-1a 64 of bytes 0..39, then the body.
uint64_t checksum(const std::vector<unsigned char>& b) {
  uint64_t h = 0xcbf29ce484222325ULL;
  for (std::size_t i = 0; i < b.size(); ++i) {
    if (i >= 40 && i < pursuit::agents::kQTableHeaderBytes) continue;
    h = (h ^ b[i]) * 0x100000001b3ULL;
  }
  return h;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  using namespace pursuit::agents;
  using pursuit::fuzz::require;
  if (size < 1) return 0;
  const uint8_t flags = data[0];
  std::vector<unsigned char> bytes(data + 1, data + size);
  QTableShape shape{0x5eedULL, 3, 4};
  if (bytes.size() >= kQTableHeaderBytes) {
    if (flags & 1) put_u64(bytes.data() + 40, checksum(bytes));
    if (flags & 2) shape = QTableShape{get_u64(bytes.data() + 24), get_u32(bytes.data() + 12),
                                       get_u32(bytes.data() + 16)};
  }
  QTable table(2, 2);
  table.at(1, 1) = 7.0;
  const std::string err = decode_qtable(bytes.data(), bytes.size(), "fuzz.qtable", shape, &table);
  if (!err.empty()) {
    require(err.rfind("fuzz.qtable: ", 0) == 0, "a load error does not name the file");
    require(err.find('\n') == std::string::npos, "a load error is not one line");
    require(table.states() == 2 && table.actions() == 2 && table.at(1, 1) == 7.0,
            "a failed load changed the table");
    return 0;
  }
  require(table.states() == shape.states && table.actions() == shape.actions,
          "a loaded table is not of the expected shape");
  for (double v : table.values()) require(std::isfinite(v), "a loaded table holds a non-finite value");
  return 0;
}
