#include "agents/discretizer.hpp"

#include <cmath>
#include <cstring>

#include "bus/geometry.hpp"

namespace pursuit::agents {
namespace {

constexpr uint64_t kFnvOffset = 0xcbf29ce484222325ULL;
constexpr uint64_t kFnvPrime = 0x100000001b3ULL;
// Bumped whenever the meaning of a dimension changes without its sizes or edges changing.
constexpr uint64_t kLayoutRevision = 1;

void fnv_bytes(uint64_t* h, const void* data, std::size_t n) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < n; ++i) {
    *h ^= p[i];
    *h *= kFnvPrime;
  }
}

void fnv_u64(uint64_t* h, uint64_t v) {
  unsigned char b[8];
  for (int i = 0; i < 8; ++i) b[i] = static_cast<unsigned char>(v >> (8 * i));
  fnv_bytes(h, b, 8);
}

void fnv_double(uint64_t* h, double d) {
  uint64_t bits = 0;
  std::memcpy(&bits, &d, sizeof bits);
  fnv_u64(h, bits);
}

// Three-way distance bin; NaN lands in the last bin (it compares false).
uint32_t distance_bin(double d, double near, double far) {
  if (d < near) return 0;
  if (d < far) return 1;
  return 2;
}

}  // namespace

StateLayout StateLayout::from(const ChaserParams& params) {
  StateLayout l;
  l.target_near = params.target_near;
  l.target_far = params.target_far;
  l.target_sectors = params.target_sectors < 1 ? 1 : params.target_sectors;
  l.mate_near = params.mate_near;
  l.mate_sectors = params.mate_sectors < 1 ? 1 : params.mate_sectors;
  l.wall_near = params.wall_near;
  l.spread = params.state_spread;
  l.mate_speed = params.state_mate_speed;
  l.mate_moving = 0.25 * params.own_speed;
  l.escapee_wall = params.state_escapee_wall;
  l.escapee_wall_near = params.escapee_wall_near;
  l.arena_width = params.arena_width;
  l.arena_height = params.arena_height;
  l.position_cells = params.state_position < 1 ? 1 : params.state_position;
  return l;
}

uint32_t angle_sector(double angle, uint32_t sectors) {
  if (sectors <= 1 || !std::isfinite(angle)) return 0;
  const double width = bus::kTwoPi / sectors;
  // Shift by half a sector so that sector 0 is centred on straight ahead.
  double a = bus::wrap_angle(angle) + 0.5 * width;
  if (a < 0.0) a += bus::kTwoPi;
  const auto s = static_cast<uint32_t>(a / width);
  return s >= sectors ? s - sectors : s;
}

Discretizer::Discretizer(const StateLayout& layout) : layout_(layout) {
  if (layout_.target_sectors < 1) layout_.target_sectors = 1;
  if (layout_.mate_sectors < 1) layout_.mate_sectors = 1;
  radix_ = {3,
            3,
            layout_.target_sectors,
            2,
            layout_.mate_sectors,
            2,
            3,
            layout_.spread ? 3u : 1u,
            layout_.mate_speed ? 2u : 1u,
            layout_.escapee_wall ? 3u : 1u,
            layout_.position_cells,
            layout_.position_cells};
  state_count_ = 1;
  for (uint32_t r : radix_) state_count_ *= r;
}

std::array<uint32_t, kDimCount> Discretizer::bins(const StateFacts& f) const {
  std::array<uint32_t, kDimCount> b{};
  b[static_cast<int>(Dim::kTarget)] =
      static_cast<uint32_t>(f.target) > 2 ? 2 : static_cast<uint32_t>(f.target);
  if (f.target != TargetKnowledge::kUnknown) {
    b[static_cast<int>(Dim::kTargetDistance)] =
        distance_bin(f.target_distance, layout_.target_near, layout_.target_far);
    b[static_cast<int>(Dim::kTargetAngle)] = angle_sector(f.target_angle, layout_.target_sectors);
  }
  if (f.mate_known) {
    b[static_cast<int>(Dim::kMateDistance)] = f.mate_distance < layout_.mate_near ? 0 : 1;
    b[static_cast<int>(Dim::kMateAngle)] = angle_sector(f.mate_angle, layout_.mate_sectors);
  } else {
    b[static_cast<int>(Dim::kMateDistance)] = 1;  // no teammate in reach looks like a far one
  }
  if (f.mate_known && f.mate_heading_known && std::isfinite(f.mate_heading_offset)) {
    b[static_cast<int>(Dim::kMateHeading)] =
        std::fabs(bus::wrap_angle(f.mate_heading_offset)) < 0.5 * bus::kPi ? 0 : 1;
  } else {
    b[static_cast<int>(Dim::kMateHeading)] = 1;
  }
  if (f.wall_distance < layout_.wall_near) {
    const bool ahead =
        std::isfinite(f.wall_angle) && std::fabs(bus::wrap_angle(f.wall_angle)) <= 0.5 * bus::kPi;
    b[static_cast<int>(Dim::kWall)] = ahead ? 1 : 2;
  }
  if (layout_.spread && f.slot_known && std::isfinite(f.slot_offset)) {
    const double s = bus::wrap_angle(f.slot_offset);
    b[static_cast<int>(Dim::kSpread)] = std::fabs(s) < layout_.slot_tolerance ? 0 : (s > 0.0 ? 1 : 2);
  }
  if (layout_.mate_speed) {
    b[static_cast<int>(Dim::kMateSpeed)] =
        f.mate_known && f.mate_speed_known && f.mate_speed > layout_.mate_moving ? 0 : 1;
  }
  if (layout_.escapee_wall && f.target != TargetKnowledge::kUnknown && f.target_position_known) {
    const double n = layout_.escapee_wall_near;
    const bus::Point p = f.target_position;
    const uint32_t walls = (p.x < n || p.x > layout_.arena_width - n ? 1u : 0u) +
                           (p.y < n || p.y > layout_.arena_height - n ? 1u : 0u);
    b[static_cast<int>(Dim::kEscapeeWall)] = walls;
  }
  if (layout_.position_cells > 1) {
    const auto cell = [&](double v, double size) {
      if (!std::isfinite(v) || !(size > 0.0)) return 0u;
      const double c = std::floor(v / size * layout_.position_cells);
      if (c <= 0.0) return 0u;
      const auto i = static_cast<uint32_t>(c);
      return i >= layout_.position_cells ? layout_.position_cells - 1 : i;
    };
    b[static_cast<int>(Dim::kPositionX)] = cell(f.own_position.x, layout_.arena_width);
    b[static_cast<int>(Dim::kPositionY)] = cell(f.own_position.y, layout_.arena_height);
  }
  return b;
}

uint32_t Discretizer::index(const StateFacts& facts) const {
  const std::array<uint32_t, kDimCount> b = bins(facts);
  uint32_t index = 0;
  for (int i = 0; i < kDimCount; ++i) index = index * radix_[i] + b[i];
  return index;
}

uint64_t Discretizer::signature(uint32_t action_count) const {
  uint64_t h = kFnvOffset;
  fnv_u64(&h, kLayoutRevision);
  fnv_u64(&h, kBaseDimCount);
  for (int i = 0; i < kBaseDimCount; ++i) fnv_u64(&h, radix_[i]);
  fnv_double(&h, layout_.target_near);
  fnv_double(&h, layout_.target_far);
  fnv_double(&h, layout_.mate_near);
  fnv_double(&h, layout_.wall_near);
  fnv_u64(&h, action_count);
  // Optional dimensions only when enabled, so the original grid keeps its signature (and files).
  if (layout_.spread) {
    fnv_u64(&h, 0x5350u);
    fnv_double(&h, layout_.slot_tolerance);
  }
  if (layout_.mate_speed) {
    fnv_u64(&h, 0x4d53u);
    fnv_double(&h, layout_.mate_moving);
  }
  if (layout_.escapee_wall) {
    fnv_u64(&h, 0x4557u);
    fnv_double(&h, layout_.escapee_wall_near);
    fnv_double(&h, layout_.arena_width);
    fnv_double(&h, layout_.arena_height);
  }
  if (layout_.position_cells > 1) {
    fnv_u64(&h, 0x5859u);
    fnv_u64(&h, layout_.position_cells);
    fnv_double(&h, layout_.arena_width);
    fnv_double(&h, layout_.arena_height);
  }
  return h;
}

}  // namespace pursuit::agents
