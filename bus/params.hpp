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
// default, its help and its range live in one place, beside the field; check() asks
// check_ranges() for the ranges (so a struct built in code, or sent over the wire, meets the same
// bounds as one read from a file) and adds only the rules across fields. Supported field types:
// bool, int32_t, uint32_t, uint64_t, double, std::string, and std::vector<Rect> (obstacles).

#include <cmath>
#include <cstdio>
#include <string>
#include <type_traits>

namespace pursuit::bus {

/// An axis-aligned rectangle (an obstacle of the arena): lower-left corner and size.
struct Rect {
  double x = 0.0;
  double y = 0.0;
  double width = 0.0;
  double height = 0.0;
};

namespace detail {

/// A visitor that keeps the first ranged number outside its [lo, hi] (or not finite).
class RangeCheck {
 public:
  explicit RangeCheck(std::string section) : section_(std::move(section)) {}

  template <class T>
  void operator()(const char* /*key*/, T& /*value*/, const char* /*help*/) {}
  template <class T, class B>
  void operator()(const char* key, T& value, const char* /*help*/, B lo, B hi) {
    if constexpr (std::is_arithmetic_v<T>) {
      if (!error_.empty()) return;
      const T min = static_cast<T>(lo);
      const T max = static_cast<T>(hi);
      if constexpr (std::is_floating_point_v<T>) {
        if (!std::isfinite(value)) {
          error_ = name(key) + " (" + text(value) + ") must be a finite number";
          return;
        }
      }
      if (!(value >= min && value <= max)) {
        error_ = name(key) + " (" + text(value) + ") must be within [" + text(min) + ", " + text(max) + "]";
      }
    }
  }
  const std::string& error() const { return error_; }

 private:
  std::string name(const char* key) const { return section_ + "." + key; }
  template <class T>
  static std::string text(T v) {
    char buf[48];
    std::snprintf(buf, sizeof buf, "%.10g", static_cast<double>(v));
    return buf;
  }

  std::string section_;
  std::string error_;
};

}  // namespace detail

/// "" if every ranged field of `params` (the [lo, hi] its visit() declares) holds a value within
/// its range, else a one-line message naming the first one ("world.robot_radius (0) must be
/// within [0.1, 100000]"). `params` is a copy: visit() takes its fields by reference.
template <class P>
std::string check_ranges(P params, const std::string& section) {
  detail::RangeCheck check(section);
  params.visit(check);
  return check.error();
}

}  // namespace pursuit::bus
