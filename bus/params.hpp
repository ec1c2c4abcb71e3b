#pragma once
// The convention every parameter struct follows (WorldParams, ChaserParams, EscapeeParams,
// BusParams, RunParams): plain fields with defaults, plus
//
//   template <class V> void visit(V& v) {
//     v("arena_width", arena_width, "arena width in units", 20.0, 1e6);   // number with [min, max]
//     v("obstacles", obstacles, "...");                                   // see ParamVisitor
//   }
//   std::string check() const;   // cross-field rules; "" if fine, else a one-line message that
//                                // names the keys ("world.far_range (40) must be >= world.near_range (50)")
//
// The config parser (tools/config.*) walks `visit` to read TOML, apply --set KEY=VALUE, print
// --help with defaults, and write the effective config back as canonical TOML. So a key, its
// default, its help and its range live in one place, beside the field. Supported field types:
// bool, int32_t, uint32_t, uint64_t, double, std::string, and std::vector<Rect> (obstacles).

#include <string>

namespace pursuit::bus {

/// An axis-aligned rectangle (an obstacle of the arena): lower-left corner and size.
struct Rect {
  double x = 0.0;
  double y = 0.0;
  double width = 0.0;
  double height = 0.0;
};

}  // namespace pursuit::bus
