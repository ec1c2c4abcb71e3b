#pragma once
// The Q table (the paper's "2-dimensional array"): one row of action values per state.

#include <cstdint>
#include <vector>

namespace pursuit::agents {

/// Action values Q(s, a) of one chaser, states x actions doubles, row-major.
class QTable {
 public:
  /// An empty table (no states).
  QTable() = default;
  /// A zero table of `states` x `actions`.
  QTable(uint32_t states, uint32_t actions)
      : states_(states),
        actions_(actions),
        values_(static_cast<std::size_t>(states) * actions, 0.0) {}

  uint32_t states() const { return states_; }
  uint32_t actions() const { return actions_; }
  /// Q(s, a); s < states(), a < actions().
  double& at(uint32_t s, uint32_t a) { return values_[static_cast<std::size_t>(s) * actions_ + a]; }
  /// Q(s, a); s < states(), a < actions().
  double at(uint32_t s, uint32_t a) const {
    return values_[static_cast<std::size_t>(s) * actions_ + a];
  }
  /// The action values of state s.
  const double* row(uint32_t s) const {
    return values_.data() + static_cast<std::size_t>(s) * actions_;
  }
  /// The action values of state s.
  double* row(uint32_t s) { return values_.data() + static_cast<std::size_t>(s) * actions_; }
  /// All values, row-major (for the file format).
  const std::vector<double>& values() const { return values_; }
  /// All values, row-major (for the file format).
  std::vector<double>& values() { return values_; }

  /// Fills every value uniform in [-scale, scale) from Rng::split(seed, kQInit, {robot_id}), so a
  /// fresh chaser breaks ties differently from its teammates but reproducibly.
  void randomize(uint64_t seed, int32_t robot_id, double scale);

  /// Training rounds whose updates this table holds (carried in its file).
  uint32_t rounds_trained() const { return rounds_trained_; }
  void set_rounds_trained(uint32_t rounds) { rounds_trained_ = rounds; }

 private:
  uint32_t states_ = 0;
  uint32_t actions_ = 0;
  std::vector<double> values_;
  uint32_t rounds_trained_ = 0;
};

/// A robot id as a stream key (ids are signed: the escapee is -1).
inline uint64_t robot_key(int32_t robot_id) {
  return static_cast<uint64_t>(static_cast<int64_t>(robot_id));
}

}  // namespace pursuit::agents
