#include "tools/render.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <stdexcept>

extern char** environ;

namespace pursuit::tools {
namespace {

constexpr int kMargin = 6;
constexpr int kCaption = 16;  // pixels above the arena for the caption
constexpr int kChaserColours = 7;

// A 3x5 pixel font: each glyph five rows of three bits, most significant bit left.
struct Glyph {
  char c;
  uint8_t rows[5];
};
constexpr Glyph kFont[] = {
    {'0', {7, 5, 5, 5, 7}}, {'1', {2, 6, 2, 2, 7}}, {'2', {7, 1, 7, 4, 7}}, {'3', {7, 1, 7, 1, 7}},
    {'4', {5, 5, 7, 1, 1}}, {'5', {7, 4, 7, 1, 7}}, {'6', {7, 4, 7, 5, 7}}, {'7', {7, 1, 1, 1, 1}},
    {'8', {7, 5, 7, 5, 7}}, {'9', {7, 5, 7, 1, 7}}, {'-', {0, 0, 7, 0, 0}}, {'A', {2, 5, 7, 5, 5}},
    {'B', {6, 5, 6, 5, 6}}, {'C', {3, 4, 4, 4, 3}}, {'D', {6, 5, 5, 5, 6}}, {'E', {7, 4, 6, 4, 7}},
    {'L', {4, 4, 4, 4, 7}}, {'N', {6, 5, 5, 5, 5}}, {'O', {2, 5, 5, 5, 2}}, {'P', {6, 5, 6, 4, 4}},
    {'R', {6, 5, 6, 5, 5}}, {'T', {7, 2, 2, 2, 2}}, {'U', {5, 5, 5, 5, 7}}, {'V', {5, 5, 5, 5, 2}},
    {'Y', {5, 5, 2, 2, 2}},
};

// A pixel coordinate that can be drawn: finite and within a million pixels of the frame (a frame is
// at most a few thousand wide). Anything beyond, such as a damaged recording's 1e300, is not drawn:
// converting it to int is undefined, and a shape around it would be scanned for ever.
bool drawable(double v) { return std::isfinite(v) && std::fabs(v) < 1e6; }

class Canvas {
 public:
  explicit Canvas(Frame* f) : f_(f) {}
  void dot(int x, int y, uint8_t c) {
    if (x >= 0 && y >= 0 && x < f_->width && y < f_->height) f_->pixels[static_cast<std::size_t>(y) * f_->width + x] = c;
  }
  void fill_rect(int x0, int y0, int x1, int y1, uint8_t c) {
    for (int y = std::max(0, y0); y <= std::min(f_->height - 1, y1); ++y) {
      for (int x = std::max(0, x0); x <= std::min(f_->width - 1, x1); ++x) dot(x, y, c);
    }
  }
  void line(double x0, double y0, double x1, double y1, uint8_t c, int thick = 1) {
    if (!drawable(x0) || !drawable(y0) || !drawable(x1) || !drawable(y1)) return;
    const double len = std::hypot(x1 - x0, y1 - y0);
    const int steps = std::max(1, static_cast<int>(std::ceil(len)));
    if (steps > 20000) return;  // far outside any frame: not drawn
    for (int i = 0; i <= steps; ++i) {
      const double t = static_cast<double>(i) / steps;
      const int x = static_cast<int>(std::lround(x0 + (x1 - x0) * t));
      const int y = static_cast<int>(std::lround(y0 + (y1 - y0) * t));
      if (thick <= 1) {
        dot(x, y, c);
      } else {
        fill_rect(x - thick / 2, y - thick / 2, x + (thick - 1) / 2, y + (thick - 1) / 2, c);
      }
    }
  }
  void disc(double cx, double cy, double r, uint8_t c) {
    if (!drawable(cx) || !drawable(cy) || !(r >= 0 && r <= 5000)) return;
    const int x0 = static_cast<int>(std::floor(cx - r)), x1 = static_cast<int>(std::ceil(cx + r));
    const int y0 = static_cast<int>(std::floor(cy - r)), y1 = static_cast<int>(std::ceil(cy + r));
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) {
        if ((x - cx) * (x - cx) + (y - cy) * (y - cy) <= r * r) dot(x, y, c);
      }
    }
  }
  // An arc of radius r from angle a0 to a1 (radians, counter-clockwise on screen with y up).
  void arc(double cx, double cy, double r, double a0, double a1, uint8_t c) {
    if (!drawable(cx) || !drawable(cy) || !(r >= 0 && r <= 5000) || !std::isfinite(a0) || !std::isfinite(a1) ||
        std::fabs(a1 - a0) > 8 * M_PI) {
      return;
    }
    const int steps = std::max(8, static_cast<int>(std::ceil(r * std::fabs(a1 - a0))));
    double px = cx + r * std::cos(a0), py = cy - r * std::sin(a0);
    for (int i = 1; i <= steps; ++i) {
      const double a = a0 + (a1 - a0) * i / steps;
      const double x = cx + r * std::cos(a), y = cy - r * std::sin(a);
      line(px, py, x, y, c);
      px = x;
      py = y;
    }
  }
  void text(int x, int y, const std::string& s, uint8_t c, int scale) {
    for (char ch : s) {
      for (const Glyph& g : kFont) {
        if (g.c != ch) continue;
        for (int row = 0; row < 5; ++row) {
          for (int col = 0; col < 3; ++col) {
            if (g.rows[row] & (4 >> col)) fill_rect(x + col * scale, y + row * scale, x + (col + 1) * scale - 1, y + (row + 1) * scale - 1, c);
          }
        }
      }
      x += 4 * scale;
    }
  }

 private:
  Frame* f_;
};

uint8_t colour_of(int32_t id) {
  if (id == bus::kEscapeeId) return kEscapeeColour;
  return static_cast<uint8_t>(kFirstChaserColour + (id - 1) % kChaserColours);
}

}  // namespace

const std::array<std::array<uint8_t, 3>, 16>& frame_palette() {
  // The page's colours (tools/web/view.js), and a few greys.
  static const std::array<std::array<uint8_t, 3>, 16> p{{
      {255, 255, 255}, {0, 0, 0},       {51, 51, 51},    {141, 141, 141}, {198, 40, 40},  {21, 101, 192},
      {46, 125, 50},   {106, 27, 154},  {0, 131, 143},   {239, 108, 0},   {78, 52, 46},   {173, 20, 87},
      {232, 238, 246}, {255, 179, 0},   {100, 181, 246}, {200, 200, 200},
  }};
  return p;
}

Frame draw_frame(const ViewSnapshot& v, int width) {
  const ViewScene& sc = v.scene;
  const double aw = sc.arena_width > 0 ? sc.arena_width : 1.0;
  const double ah = sc.arena_height > 0 ? sc.arena_height : 1.0;
  width = std::clamp(width, 64, 4096);
  const double s = (width - 2.0 * kMargin) / aw;
  Frame f;
  f.width = width;
  f.height = static_cast<int>(std::lround(ah * s)) + 2 * kMargin + kCaption;
  f.pixels.assign(static_cast<std::size_t>(f.width) * f.height, kBackground);
  Canvas c(&f);
  const auto X = [&](double x) { return kMargin + x * s; };
  const auto Y = [&](double y) { return kCaption + kMargin + (ah - y) * s; };

  // Walls and obstacles.
  for (int t = 0; t < 2; ++t) {
    c.line(X(0) - t, Y(0) + t, X(aw) + t, Y(0) + t, kWall);
    c.line(X(0) - t, Y(ah) - t, X(aw) + t, Y(ah) - t, kWall);
    c.line(X(0) - t, Y(0) + t, X(0) - t, Y(ah) - t, kWall);
    c.line(X(aw) + t, Y(0) + t, X(aw) + t, Y(ah) - t, kWall);
  }
  for (const bus::Rect& o : sc.obstacles) {
    c.fill_rect(static_cast<int>(std::lround(X(o.x))), static_cast<int>(std::lround(Y(o.y + o.height))),
                static_cast<int>(std::lround(X(o.x + o.width))), static_cast<int>(std::lround(Y(o.y))), kObstacle);
  }
  std::string caption;
  if (v.state) {
    const bus::WorldState& st = *v.state;
    caption = "ROUND " + std::to_string(st.round) + "  CYCLE " + std::to_string(st.cycle);
    const int n = std::min<int>(st.robot_count, bus::kMaxRobots);
    const auto pos = [&](int32_t id, double* x, double* y) {
      for (int i = 0; i < n; ++i) {
        if (st.robots[static_cast<std::size_t>(i)].id == id) {
          *x = X(st.robots[static_cast<std::size_t>(i)].pose.x);
          *y = Y(st.robots[static_cast<std::size_t>(i)].pose.y);
          return true;
        }
      }
      return false;
    };
    // Fields.
    for (int i = 0; i < n; ++i) {
      const bus::RobotPose& r = st.robots[static_cast<std::size_t>(i)];
      const double cx = X(r.pose.x), cy = Y(r.pose.y), h = r.pose.heading;
      const uint8_t col = kLight;
      c.arc(cx, cy, sc.near_range * s, 0, 2 * M_PI, col);
      if (sc.far_range > 0) {
        const double a0 = h - sc.far_half_angle, a1 = h + sc.far_half_angle;
        const double rr = std::min(sc.far_range, std::hypot(aw, ah)) * s;
        c.arc(cx, cy, rr, a0, a1, col);
        c.line(cx, cy, cx + rr * std::cos(a0), cy - rr * std::sin(a0), col);
        c.line(cx, cy, cx + rr * std::cos(a1), cy - rr * std::sin(a1), col);
      }
    }
    // Trails.
    for (std::size_t i = 0; i < v.trails.size() && static_cast<int>(i) < n; ++i) {
      const auto& t = v.trails[i];
      for (std::size_t k = 1; k < t.size(); ++k) {
        c.line(X(t[k - 1].first), Y(t[k - 1].second), X(t[k].first), Y(t[k].second), colour_of(st.robots[i].id));
      }
    }
    // Who sensed whom, and the reports each chaser had.
    for (int i = 0; i < n; ++i) {
      const bus::RobotPose& r = st.robots[static_cast<std::size_t>(i)];
      for (int m = 0; m < n; ++m) {
        const int32_t other = st.robots[static_cast<std::size_t>(m)].id;
        double x = 0, y = 0;
        if (m != i && (st.sees[static_cast<std::size_t>(i)] & bus::sight_bit(other)) && pos(other, &x, &y)) {
          c.line(X(r.pose.x), Y(r.pose.y), x, y, kSightLine);
        }
      }
      if (!(st.acted & (1u << i)) || r.id == bus::kEscapeeId) continue;
      const bus::Trace& t = st.traces[static_cast<std::size_t>(i)];
      for (int sender = 1; sender <= bus::kMaxChasers; ++sender) {
        double x = 0, y = 0;
        if ((t.reports & (1u << (sender - 1))) && pos(sender, &x, &y)) {
          // Half-way only, from the sender: a report travels to the receiver.
          c.line(x, y, (x + X(r.pose.x)) / 2, (y + Y(r.pose.y)) / 2, kReportLine);
        }
      }
      const uint8_t col = colour_of(r.id);
      if (t.estimate_known) {  // its estimate of the escapee: a cross
        const double ex = X(t.estimate_x), ey = Y(t.estimate_y);
        c.line(ex - 4, ey - 4, ex + 4, ey + 4, col);
        c.line(ex - 4, ey + 4, ex + 4, ey - 4, col);
      }
      if (t.mate != 0 && t.mate_forecast) {  // the Kalman forecast of its teammate: a square
        const double mx = X(t.mate_x), my = Y(t.mate_y);
        c.line(mx - 4, my - 4, mx + 4, my - 4, col);
        c.line(mx + 4, my - 4, mx + 4, my + 4, col);
        c.line(mx + 4, my + 4, mx - 4, my + 4, col);
        c.line(mx - 4, my + 4, mx - 4, my - 4, col);
      }
    }
    // Robots, heading, id.
    for (int i = 0; i < n; ++i) {
      const bus::RobotPose& r = st.robots[static_cast<std::size_t>(i)];
      const double cx = X(r.pose.x), cy = Y(r.pose.y), rad = std::max(3.0, sc.robot_radius * s);
      c.disc(cx, cy, rad, colour_of(r.id));
      c.line(cx, cy, cx + std::cos(r.pose.heading) * rad * 1.8, cy - std::sin(r.pose.heading) * rad * 1.8, kInk, 2);
      const std::string id = std::to_string(r.id);
      const int scale = rad >= 8 ? 2 : 1;
      if (!drawable(cx) || !drawable(cy)) continue;
      c.text(static_cast<int>(cx) - static_cast<int>(id.size()) * 2 * scale + scale / 2,
             static_cast<int>(cy) - 5 * scale / 2, id, kBackground, scale);
    }
  }
  if (v.last_capture && v.state && v.last_capture->round == v.state->round) {
    const double x = X(v.last_capture->x), y = Y(v.last_capture->y);
    c.line(x - 10, y - 10, x + 10, y + 10, kInk, 3);
    c.line(x + 10, y - 10, x - 10, y + 10, kInk, 3);
    caption += "  CAPTURED BY " + std::to_string(v.last_capture->captor);
  }
  c.text(kMargin, 3, caption, kInk, 2);
  return f;
}

// ---------------------------------------------------------------------------------------------
// GIF

GifWriter::GifWriter(const std::string& path, int width, int height) : path_(path), width_(width), height_(height) {
  if (width < 1 || height < 1 || width > 65535 || height > 65535) throw std::runtime_error(path + ": bad frame size");
  file_ = std::fopen(path.c_str(), "wb");
  if (!file_) throw std::runtime_error(path + ": cannot write: " + std::strerror(errno));
  const auto u16 = [](int v) { return std::array<uint8_t, 2>{static_cast<uint8_t>(v & 0xFF), static_cast<uint8_t>(v >> 8)}; };
  put("GIF89a", 6);
  put(u16(width).data(), 2);
  put(u16(height).data(), 2);
  const uint8_t screen[] = {0xB3, 0, 0};  // a 16-colour global table, 8 bits per primary
  put(screen, 3);
  for (const auto& rgb : frame_palette()) put(rgb.data(), 3);
  const uint8_t loop[] = {0x21, 0xFF, 11, 'N', 'E', 'T', 'S', 'C', 'A', 'P', 'E', '2', '.', '0', 3, 1, 0, 0, 0};
  put(loop, sizeof loop);
}

GifWriter::~GifWriter() {
  if (file_) {
    std::fputc(0x3B, file_);
    std::fclose(file_);
  }
}

void GifWriter::put(const void* data, std::size_t size) {
  if (std::fwrite(data, 1, size, file_) != size) throw std::runtime_error(path_ + ": write failed: " + std::strerror(errno));
}

void GifWriter::add(const Frame& frame, int delay_cs) {
  if (!file_) throw std::runtime_error(path_ + ": already closed");
  if (frame.width != width_ || frame.height != height_) throw std::runtime_error(path_ + ": a frame of another size");
  delay_cs = std::clamp(delay_cs, 1, 65535);
  const uint8_t control[] = {0x21, 0xF9, 4, 0, static_cast<uint8_t>(delay_cs & 0xFF), static_cast<uint8_t>(delay_cs >> 8), 0, 0};
  put(control, sizeof control);
  const uint8_t image[] = {0x2C, 0, 0, 0, 0, static_cast<uint8_t>(width_ & 0xFF), static_cast<uint8_t>(width_ >> 8),
                           static_cast<uint8_t>(height_ & 0xFF), static_cast<uint8_t>(height_ >> 8), 0};
  put(image, sizeof image);

  // LZW with a 4-bit alphabet: codes grow from 5 to 12 bits; at 4096 codes the table starts again.
  constexpr int kMinCode = 4;
  constexpr int kClear = 1 << kMinCode;
  constexpr int kEnd = kClear + 1;
  std::vector<int16_t> next_code(4096 * 16, -1);  // (prefix code, symbol) -> code
  std::vector<uint8_t> bytes;
  uint32_t bits = 0;
  int nbits = 0;
  int width = kMinCode + 1;
  int next = kEnd + 1;
  const auto emit = [&](int code) {
    bits |= static_cast<uint32_t>(code) << nbits;
    nbits += width;
    while (nbits >= 8) {
      bytes.push_back(static_cast<uint8_t>(bits & 0xFF));
      bits >>= 8;
      nbits -= 8;
    }
  };
  emit(kClear);
  const std::vector<uint8_t>& px = frame.pixels;
  int prefix = px.empty() ? 0 : (px[0] & 0x0F);
  for (std::size_t i = 1; i < px.size(); ++i) {
    const int sym = px[i] & 0x0F;
    const std::size_t key = static_cast<std::size_t>(prefix) * 16 + static_cast<std::size_t>(sym);
    if (next_code[key] >= 0) {
      prefix = next_code[key];
      continue;
    }
    emit(prefix);
    next_code[key] = static_cast<int16_t>(next++);
    if (next > (1 << width) && width < 12) width++;
    if (next == 4096) {
      emit(kClear);
      std::fill(next_code.begin(), next_code.end(), static_cast<int16_t>(-1));
      width = kMinCode + 1;
      next = kEnd + 1;
    }
    prefix = sym;
  }
  emit(prefix);
  emit(kEnd);
  if (nbits > 0) bytes.push_back(static_cast<uint8_t>(bits & 0xFF));
  const uint8_t min_code = kMinCode;
  put(&min_code, 1);
  for (std::size_t at = 0; at < bytes.size(); at += 255) {
    const auto n = static_cast<uint8_t>(std::min<std::size_t>(255, bytes.size() - at));
    put(&n, 1);
    put(bytes.data() + at, n);
  }
  const uint8_t end = 0;
  put(&end, 1);
}

void GifWriter::close() {
  if (!file_) return;
  std::FILE* f = file_;
  file_ = nullptr;
  const bool ok = std::fputc(0x3B, f) != EOF;
  if (std::fclose(f) != 0 || !ok) throw std::runtime_error(path_ + ": write failed: " + std::strerror(errno));
}

// ---------------------------------------------------------------------------------------------
// mp4 through ffmpeg

namespace {

uint64_t big_endian(const unsigned char* p, int n) {
  uint64_t v = 0;
  for (int i = 0; i < n; ++i) v = (v << 8) | p[i];
  return v;
}

}  // namespace

bool whole_mp4(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return false;
  bool moov = false, mdat = false, ok = true;
  uint64_t at = 0;
  std::fseek(f, 0, SEEK_END);
  const long end = std::ftell(f);
  while (ok && end > 0 && at < static_cast<uint64_t>(end)) {
    unsigned char head[16];
    if (std::fseek(f, static_cast<long>(at), SEEK_SET) != 0 || std::fread(head, 1, 8, f) != 8) {
      ok = false;
      break;
    }
    uint64_t size = big_endian(head, 4);
    if (size == 1) {
      ok = std::fread(head + 8, 1, 8, f) == 8;
      size = big_endian(head + 8, 8);
    } else if (size == 0) {
      size = static_cast<uint64_t>(end) - at;  // the last box runs to the end of the file
    }
    const std::string type(reinterpret_cast<const char*>(head) + 4, 4);
    moov |= type == "moov";
    mdat |= type == "mdat";
    if (size < 8) ok = false;
    at += size;
  }
  std::fclose(f);
  return ok && end > 0 && at == static_cast<uint64_t>(end) && moov && mdat;
}

Mp4Writer::Mp4Writer(const std::string& path, int width, int height, double fps) : path_(path) {
  if (::access("/usr/bin/ffmpeg", X_OK) != 0) {
    throw std::runtime_error(path + ": mp4 needs ffmpeg (sudo apt-get install -y ffmpeg); .gif needs nothing");
  }
  // H.264 in yuv420p wants even sizes.
  width_ = width & ~1;
  height_ = height & ~1;
  if (width_ < 2 || height_ < 2) throw std::runtime_error(path + ": bad frame size");
  int in[2];
  if (::pipe(in) != 0) throw std::runtime_error(path + ": pipe: " + std::strerror(errno));
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, in[0], STDIN_FILENO);
  posix_spawn_file_actions_addclose(&actions, in[1]);
  const std::string size = std::to_string(width_) + "x" + std::to_string(height_);
  const std::string rate = std::to_string(fps);
  std::vector<std::string> args{"ffmpeg", "-y", "-loglevel", "error", "-f", "rawvideo", "-pix_fmt", "rgb24",
                                "-s", size, "-r", rate, "-i", "-", "-pix_fmt", "yuv420p", "-c:v", "libx264", path};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const int rc = posix_spawn(&pid_, "/usr/bin/ffmpeg", &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(in[0]);
  if (rc != 0) {
    ::close(in[1]);
    throw std::runtime_error(path + ": cannot start ffmpeg: " + std::strerror(rc));
  }
  pipe_ = in[1];
  rgb_.resize(static_cast<std::size_t>(width_) * height_ * 3);
}

Mp4Writer::~Mp4Writer() {
  if (pipe_ < 0) return;
  ::close(pipe_);
  int status = 0;
  ::waitpid(pid_, &status, 0);
  std::remove(path_.c_str());  // not closed: an export that failed part-way leaves no half file
}

void Mp4Writer::add(const Frame& f) {
  if (pipe_ < 0) throw std::runtime_error(path_ + ": already closed");
  if (f.width < width_ || f.height < height_) throw std::runtime_error(path_ + ": a frame of another size");
  const auto& pal = frame_palette();
  for (int y = 0; y < height_; ++y) {
    for (int x = 0; x < width_; ++x) {
      const auto& p = pal[f.pixels[static_cast<std::size_t>(y) * f.width + x] & 0x0F];
      std::memcpy(&rgb_[(static_cast<std::size_t>(y) * width_ + x) * 3], p.data(), 3);
    }
  }
  std::size_t off = 0;
  while (write_ok_ && off < rgb_.size()) {
    const ssize_t n = ::write(pipe_, rgb_.data() + off, rgb_.size() - off);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) write_ok_ = false;
    else off += static_cast<std::size_t>(n);
  }
  ++frames_;
}

void Mp4Writer::close() {
  if (pipe_ < 0) return;
  ::close(pipe_);
  pipe_ = -1;
  int status = 0;
  ::waitpid(pid_, &status, 0);
  std::string why;
  if (!write_ok_ || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    why = "ffmpeg failed (exit " + std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) + ")";
  } else if (frames_ == 0) {
    why = "no frames";
  } else if (!whole_mp4(path_)) {
    // ffmpeg exits 0 after "Error closing file" (a full disk): the file lacks its index.
    why = "ffmpeg wrote an incomplete file (a full disk?)";
  }
  if (!why.empty()) {
    std::remove(path_.c_str());
    throw std::runtime_error(path_ + ": " + why);
  }
}

}  // namespace pursuit::tools
