#pragma once
// Frames of the web view's arena drawn without a browser, for `pursuit replay --export`: the same
// scene (walls, obstacles, far-field fans and near-field circles, trails, sight lines, teammate
// reports, estimates and forecasts, robots with heading and id, the capture mark) on a 16-colour
// palette, and an animated GIF writer (GIF89a, LZW) for them. mp4 goes through Debian's ffmpeg.

#include <array>
#include <cstdint>
#include <cstdio>
#include <sys/types.h>

#include <string>
#include <vector>

#include "tools/state_source.hpp"

namespace pursuit::tools {

/// An image of palette indices, row-major, (0, 0) top left.
struct Frame {
  int width = 0;
  int height = 0;
  std::vector<uint8_t> pixels;
};

/// The 16 colours frames use, RGB.
const std::array<std::array<uint8_t, 3>, 16>& frame_palette();

/// Palette indices of a few things, for tests.
enum FrameColour : uint8_t {
  kBackground = 0,
  kInk = 1,
  kWall = 2,
  kObstacle = 3,
  kEscapeeColour = 4,
  kFirstChaserColour = 5,  // chasers 5..11 by (id - 1) % 7
  kFieldTint = 12,
  kSightLine = 13,
  kReportLine = 14,
  kLight = 15,
};

/// Draws the arena of `view` (its scene and state) into a frame `width` pixels wide, its height
/// to the arena's aspect; the caption line at the top says round and cycle.
Frame draw_frame(const ViewSnapshot& view, int width);

/// Writes an animated GIF, frame by frame. Throws std::runtime_error naming the file.
class GifWriter {
 public:
  /// Creates `path` for frames of `width` x `height`; they loop for ever.
  GifWriter(const std::string& path, int width, int height);
  ~GifWriter();
  GifWriter(const GifWriter&) = delete;
  GifWriter& operator=(const GifWriter&) = delete;

  /// Adds a frame shown for `delay_cs` hundredths of a second.
  void add(const Frame& frame, int delay_cs);
  /// Writes the trailer and closes the file (also on destruction, then without throwing).
  void close();

 private:
  void put(const void* data, std::size_t size);
  std::string path_;
  std::FILE* file_ = nullptr;
  int width_;
  int height_;
};

/// Writes frames as an H.264 mp4 through ffmpeg (Debian's package ffmpeg), one at a time (a long
/// round at a large width never needs all its frames in memory). Throws with the apt line when
/// ffmpeg is missing, or naming the file when it fails; a file not closed, or that ffmpeg left
/// incomplete, is removed.
class Mp4Writer {
 public:
  Mp4Writer(const std::string& path, int width, int height, double fps);
  ~Mp4Writer();
  Mp4Writer(const Mp4Writer&) = delete;
  Mp4Writer& operator=(const Mp4Writer&) = delete;

  /// Sends a frame (its top-left width x height, even sizes).
  void add(const Frame& frame);
  /// Waits for ffmpeg and checks the file is a whole mp4; throws naming the file otherwise.
  void close();

 private:
  std::string path_;
  pid_t pid_ = -1;
  int pipe_ = -1;
  int width_ = 0;
  int height_ = 0;
  std::size_t frames_ = 0;
  bool write_ok_ = true;
  std::vector<uint8_t> rgb_;
};

/// Whether `path` is a whole mp4: top-level boxes that tile the file, with its index (moov) and
/// its data (mdat).
bool whole_mp4(const std::string& path);

}  // namespace pursuit::tools
