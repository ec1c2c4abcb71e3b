#include "tools/replay_source.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "tools/config.hpp"
#include "tools/rounds_csv.hpp"

namespace pursuit::tools {

bus::WorldState state_of(const RecordedRound& round, std::size_t frame, uint64_t experiment_id,
                         const ReplayFacts& facts) {
  bus::WorldState s;
  s.experiment_id = experiment_id;
  s.round = round.round;
  s.escapee_strategy = facts.escapee_strategy;
  s.sleep_ms = facts.sleep_ms;
  s.rounds_done = facts.rounds_done;
  s.captures = facts.captures;
  if (round.frames.empty()) return s;
  const RecordedCycle& f = round.frames[std::min(frame, round.frames.size() - 1)];
  s.cycle = f.cycle;
  const std::size_t n = std::min<std::size_t>(f.robots.size(), bus::kMaxRobots);
  s.robot_count = static_cast<uint8_t>(n);
  // Like the live state after cycle c: poses of c, and the sights and traces of the decisions
  // made at the cycle before (what led here).
  const RecordedCycle* before = frame > 0 ? &round.frames[std::min(frame, round.frames.size() - 1) - 1] : nullptr;
  for (std::size_t i = 0; i < n; ++i) {
    const RecordedRobot& r = f.robots[i];
    s.robots[i] = bus::RobotPose{r.id, r.pose};
    const RecordedRobot* prev = nullptr;
    if (before) {
      for (const RecordedRobot& b : before->robots) {
        if (b.id == r.id) prev = &b;
      }
    }
    if (prev) {
      s.sees[i] = static_cast<uint16_t>(prev->far_sees | prev->near_sees);
      if (prev->acted) {
        s.traces[i] = prev->trace;
        s.acted |= 1u << i;
      }
    }
  }
  s.paused = true;
  return s;
}

void ReplaySource::read_training_captures() {
  training_captured_.clear();
  const std::filesystem::path csv = std::filesystem::path(path_).parent_path() / "rounds.csv";
  std::ifstream in(csv, std::ios::binary);
  if (in) {
    std::ostringstream text;
    text << in.rdbuf();
    try {
      std::vector<uint8_t> captured;
      read_rounds_csv(text.str(), csv.string(), {"phase", "captured"}, [&](const RoundsCsvRow& r) {
        if (r.training()) captured.push_back(r.flag("captured") ? 1 : 0);
      });
      // The run's own: every recorded training round agrees with it (a moved recording may sit
      // beside another run's rounds.csv).
      bool agrees = true;
      for (const RecordedRoundInfo& r : recording_.rounds()) {
        if (r.evaluation) continue;
        agrees = agrees && r.training_round >= 1 && r.training_round <= captured.size() &&
                 (captured[r.training_round - 1] != 0) == r.captured;
      }
      if (agrees) {
        training_captured_ = std::move(captured);
        return;
      }
    } catch (const std::exception&) {
      // not this run's, or damaged: the recorded rounds may still say
    }
  }
  std::vector<uint8_t> captured;
  for (const RecordedRoundInfo& r : recording_.rounds()) {
    if (r.evaluation) continue;
    if (r.training_round != captured.size() + 1) return;  // not every training round is recorded
    captured.push_back(r.captured ? 1 : 0);
  }
  training_captured_ = std::move(captured);
}

ReplaySource::ReplaySource(const std::string& recording, std::optional<uint32_t> round)
    : recording_(recording), path_(recording) {
  std::string why;
  const std::optional<ViewScene> scene = scene_from_config(recording_.experiment_id(), recording_.config_text(), &why);
  if (!scene) throw std::runtime_error(recording + ": its config: " + why);
  scene_ = *scene;
  try {
    const ExperimentConfig config = parse_config(recording_.config_text(), recording);
    bus::EscapeeStrategy strategy = bus::EscapeeStrategy::kBack;
    bus::parse_escapee_strategy(config.escapee.strategy, &strategy);
    facts_.escapee_strategy = static_cast<uint8_t>(strategy);
    facts_.sleep_ms = config.run.sleep_ms;
  } catch (const std::exception&) {
    // scene_from_config read it; a key this build no longer knows leaves the defaults
  }
  read_training_captures();
  if (recording_.rounds().empty()) {
    throw std::runtime_error(recording + ": no round is recorded (record policy " + recording_.policy() +
                             "; run with --record all, or with evaluation rounds)");
  }
  std::lock_guard<std::mutex> lock(mutex_);
  show(round ? *round : recording_.rounds().front().round);
}

void ReplaySource::show(uint32_t round) {
  round_ = recording_.load(round);  // throws for a round that is not recorded
  // Done before this round: a training round k comes after k - 1; an evaluation round after the
  // checkpoint's training rounds.
  facts_.rounds_done = round_.evaluation ? round_.training_round : (round_.training_round > 0 ? round_.training_round - 1 : 0);
  facts_.captures = 0;
  facts_.captures_known = training_captured_.size() >= facts_.rounds_done;
  if (facts_.captures_known) {
    for (uint32_t k = 0; k < facts_.rounds_done; ++k) facts_.captures += training_captured_[k];
  }
  frame_ = 0;
  playing_ = false;
  board_.reset();
  board_frame_ = static_cast<std::size_t>(-1);
}

std::size_t ReplaySource::frame_now() const {
  const std::size_t last = round_.frames.empty() ? 0 : round_.frames.size() - 1;
  if (!playing_) return std::min(frame_, last);
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
  const double advanced = std::floor(elapsed * speed_ * kReplayCyclesPerSecond);
  return std::min(last, frame_ + static_cast<std::size_t>(std::max(0.0, advanced)));
}

void ReplaySource::rebuild_board(std::size_t frame) const {
  // Forward: feed the new cycles; backward (or a new round): start again from the first cycle, so
  // that trails and the Network area are those of the round up to this cycle.
  if (!board_ || frame < board_frame_ || board_frame_ == static_cast<std::size_t>(-1)) {
    board_ = std::make_unique<ViewBoard>("recording " + path_);
    board_->join(scene_);
    board_frame_ = static_cast<std::size_t>(-1);
  }
  const std::size_t from = board_frame_ == static_cast<std::size_t>(-1) ? 0 : board_frame_ + 1;
  for (std::size_t f = from; f <= frame && f < round_.frames.size(); ++f) {
    board_->on_state(state_of(round_, f, scene_.experiment_id, facts_));
  }
  if (!round_.frames.empty() && frame + 1 == round_.frames.size() && round_.captured) {
    bus::RoundResult r;
    r.experiment_id = scene_.experiment_id;
    r.round = round_.round;
    r.captured = true;
    r.captor = round_.captor;
    r.cycles = round_.cycles;
    board_->on_round(r);
  }
  board_frame_ = frame;
}

ViewSnapshot ReplaySource::snapshot() const {
  std::lock_guard<std::mutex> lock(mutex_);
  const std::size_t frame = frame_now();
  rebuild_board(frame);
  ViewSnapshot v = board_->snapshot();
  v.controllable = false;
  v.finished = false;
  const bool at_end = round_.frames.empty() || frame + 1 >= round_.frames.size();
  const bool playing = playing_ && !at_end;
  if (v.state) {
    v.state->paused = !playing;
    v.state->last_capture_cycles = round_.captured ? round_.cycles : 0;
  }
  v.network.cycles_per_second = playing ? speed_ * kReplayCyclesPerSecond : 0.0;
  ReplayInfo info;
  info.path = path_;
  info.rounds = recording_.rounds();
  info.round = round_.round;
  info.frame = frame;
  info.frames = round_.frames.size();
  info.playing = playing;
  info.speed = speed_;
  info.captures_known = facts_.captures_known;
  v.replay = info;
  return v;
}

bool ReplaySource::send(const bus::Control&, std::string* why) {
  if (why) *why = "a replay takes no run controls (use the replay bar: /api/replay)";
  return false;
}

bool ReplaySource::send(const bus::HumanInput&, std::string* why) {
  if (why) *why = "a replay has no escapee to steer";
  return false;
}

bool ReplaySource::replay(const ReplayCommand& c, std::string* why) {
  std::lock_guard<std::mutex> lock(mutex_);
  const std::size_t last = round_.frames.empty() ? 0 : round_.frames.size() - 1;
  const std::size_t now = frame_now();
  const auto hold = [&](std::size_t frame) {
    playing_ = false;
    frame_ = std::min(frame, last);
  };
  switch (c.kind) {
    case ReplayCommand::Kind::kPlay:
      frame_ = now >= last ? 0 : now;  // at the end, play the round again
      started_ = std::chrono::steady_clock::now();
      playing_ = true;
      return true;
    case ReplayCommand::Kind::kPause: hold(now); return true;
    case ReplayCommand::Kind::kStep: hold(now + 1); return true;
    case ReplayCommand::Kind::kBack: hold(now > 0 ? now - 1 : 0); return true;
    case ReplayCommand::Kind::kSeek: hold(c.value); return true;
    case ReplayCommand::Kind::kSpeed:
      frame_ = now;
      started_ = std::chrono::steady_clock::now();
      speed_ = c.speed;
      return true;
    case ReplayCommand::Kind::kRound: {
      const auto& rounds = recording_.rounds();
      if (std::none_of(rounds.begin(), rounds.end(), [&](const RecordedRoundInfo& r) { return r.round == c.value; })) {
        *why = "round " + std::to_string(c.value) + " is not recorded";
        return false;
      }
      show(c.value);
      return true;
    }
    case ReplayCommand::Kind::kNextCapture: {
      // The capture of this round if it is still ahead, else the next captured round's.
      if (round_.captured && now < last) {
        hold(last);
        return true;
      }
      for (const RecordedRoundInfo& r : recording_.rounds()) {
        if (r.round > round_.round && r.captured) {
          show(r.round);
          frame_ = round_.frames.empty() ? 0 : round_.frames.size() - 1;
          return true;
        }
      }
      *why = "no recorded capture after round " + std::to_string(round_.round);
      return false;
    }
  }
  return false;
}

}  // namespace pursuit::tools
