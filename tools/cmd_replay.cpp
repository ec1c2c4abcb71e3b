// pursuit replay RUN_DIR: the web view on a recording (recording.sqlite of a run folder): play,
// pause, step, scrub, speed, the next capture; or, with --export, one round as a GIF or mp4.

#include <signal.h>

#include <spdlog/spdlog.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <thread>

#include "tools/app.hpp"
#include "tools/commands.hpp"
#include "tools/config.hpp"
#include "tools/render.hpp"
#include "tools/replay_source.hpp"
#include "tools/web_view.hpp"

namespace pursuit::tools {
namespace {
namespace fs = std::filesystem;

struct ReplayFlags {
  std::string run;
  int64_t round = -1;
  int port = -1;
  bool open = false;
  std::string export_path;
  double fps = kReplayCyclesPerSecond;
  int width = 480;
};

std::string recording_path(const std::string& run) {
  std::error_code ec;
  if (fs::is_directory(run, ec)) {
    const fs::path p = fs::path(run) / "recording.sqlite";
    if (!fs::exists(p, ec)) {
      throw ConfigError(run + ": no recording.sqlite (the run recorded nothing: pursuit run --record eval|all|every:K)");
    }
    return p.string();
  }
  if (!fs::exists(run, ec)) throw ConfigError(run + ": no such run folder or recording");
  return run;
}

int export_round(ReplaySource& source, const ReplayFlags& f) {
  const std::string ext = fs::path(f.export_path).extension().string();
  if (ext != ".gif" && ext != ".mp4") throw ConfigError("--export " + f.export_path + ": expected a .gif or .mp4 file");
  ::signal(SIGPIPE, SIG_IGN);  // a failing ffmpeg is an error to report, not a signal to die of
  const ViewSnapshot first = source.snapshot();
  const std::size_t frames = first.replay ? first.replay->frames : 0;
  const int delay_cs = std::max(1, static_cast<int>(std::lround(100.0 / f.fps)));
  if (frames == 0) {
    throw ConfigError("--export " + f.export_path + ": round " + std::to_string(first.replay ? first.replay->round : 0) +
                      " has no recorded frames");
  }
  std::string why;
  std::optional<GifWriter> gif;
  std::optional<Mp4Writer> mp4;
  try {
    for (std::size_t i = 0; i < frames; ++i) {
      ReplayCommand seek;
      seek.kind = ReplayCommand::Kind::kSeek;
      seek.value = static_cast<uint32_t>(i);
      if (!source.replay(seek, &why)) throw std::runtime_error(f.export_path + ": frame " + std::to_string(i) + ": " + why);
      const Frame frame = draw_frame(source.snapshot(), f.width);
      if (ext == ".gif") {
        if (!gif) gif.emplace(f.export_path, frame.width, frame.height);
        // The last frame stays a second longer, so the end of the round can be seen.
        gif->add(frame, i + 1 == frames ? std::max(delay_cs, 100) : delay_cs);
      } else {
        if (!mp4) mp4.emplace(f.export_path, frame.width, frame.height, f.fps);
        mp4->add(frame);
      }
    }
    if (gif) gif->close();
    if (mp4) mp4->close();
  } catch (const std::exception&) {
    const bool created = gif.has_value() || mp4.has_value();
    gif.reset();
    mp4.reset();
    std::error_code ec;
    if (created) fs::remove(f.export_path, ec);  // no half-written file passes for an export
    throw;
  }
  std::printf("%s: round %u, %zu frames at %.0f frames/s\n", f.export_path.c_str(),
              first.replay ? first.replay->round : 0u, frames, f.fps);
  return EXIT_SUCCESS;
}

int run_replay(const ReplayFlags& f) {
  const std::string path = recording_path(f.run);
  std::optional<uint32_t> round;
  if (f.round >= 0) round = static_cast<uint32_t>(f.round);
  std::unique_ptr<ReplaySource> source;
  try {
    source = std::make_unique<ReplaySource>(path, round);
  } catch (const std::runtime_error& e) {
    throw ConfigError(e.what());
  }
  if (!f.export_path.empty()) return export_round(*source, f);
  WebView web(*source);
  web.start(f.port);
  // One line on stdout, the first: scripts read the URL from it.
  std::printf("pursuit replay: %s  (%zu recorded rounds; Ctrl-C stops)\n", web.url().c_str(),
              source->recording().rounds().size());
  std::fflush(stdout);
  if (f.open) open_in_browser(web.url());
  stop_on_signals(nullptr);
  while (!stop_signalled()) std::this_thread::sleep_for(std::chrono::milliseconds(100));  // polling a flag
  web.stop();
  return EXIT_SUCCESS;
}

}  // namespace

Command add_replay_command(CLI::App& sub) {
  auto f = std::make_shared<ReplayFlags>();
  sub.add_option("run", f->run, "a run folder (its recording.sqlite) or a recording file")->required();
  sub.add_option("--round", f->round, "the round to show first (default: the first recorded)")->check(CLI::Range(0, 1 << 30));
  sub.add_option("--port", f->port, "web page port on 127.0.0.1 (-1: 8080 if free, else any; 0: any free)")
      ->check(CLI::Range(-1, 65535));
  sub.add_flag("--open", f->open, "open the page in the desktop's browser (xdg-open)");
  sub.add_option("--export", f->export_path, "write the round as an animated .gif (or .mp4 with ffmpeg) and exit");
  sub.add_option("--fps", f->fps, "--export: frames (cycles) a second")->check(finite_range(1.0, 100.0));
  sub.add_option("--width", f->width, "--export: frame width in pixels")->check(CLI::Range(64, 4096));
  return [f] { return run_replay(*f); };
}

}  // namespace pursuit::tools
