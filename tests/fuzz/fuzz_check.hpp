#pragma once
// What every fuzz target does with a property that does not hold: say which, then abort, so
// libFuzzer saves the input as a crash and the ctest run that found it fails.

#include <cstdio>
#include <cstdlib>

namespace pursuit::fuzz {

/// Aborts with `what` unless `ok`.
inline void require(bool ok, const char* what) {
  if (ok) return;
  std::fprintf(stderr, "fuzz property failed: %s\n", what);
  std::abort();
}

}  // namespace pursuit::fuzz
