#pragma once
// Bounded waiting for the process-level tests: they poll for a condition, never sleep for ordering.

#include <chrono>
#include <functional>
#include <thread>

namespace pursuit::testing {

/// Polls `cond` every 50 ms until it holds (true) or `limit` passes (false).
inline bool wait_until(const std::function<bool()>& cond, std::chrono::milliseconds limit) {
  const auto until = std::chrono::steady_clock::now() + limit;
  while (!cond()) {
    if (std::chrono::steady_clock::now() > until) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));  // polling interval, not ordering
  }
  return true;
}

}  // namespace pursuit::testing
