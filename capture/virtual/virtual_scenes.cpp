#include "virtual/virtual_scenes.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <numbers>
#include <vector>

namespace stfx::capture {

namespace {

struct Rgb {
  std::uint8_t r = 0;
  std::uint8_t g = 0;
  std::uint8_t b = 0;
};

// splitmix64: tiny, fast and the same on every platform, which is all the
// scenes need (std:: distributions are not portable across libraries).
class SeededRandom {
 public:
  explicit SeededRandom(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }
  double uniform(double low, double high) {
    return low + (high - low) * static_cast<double>(next() >> 11) / 9007199254740992.0;  // 2^53
  }

 private:
  std::uint64_t state_;
};

std::uint8_t to_byte(double value) {
  return static_cast<std::uint8_t>(std::clamp(value, 0.0, 255.0));
}

Rgb mix(Rgb a, Rgb b, double t) {
  return {to_byte(a.r + (b.r - a.r) * t), to_byte(a.g + (b.g - a.g) * t), to_byte(a.b + (b.b - a.b) * t)};
}

// A saturated colour of hue `hue` in [0, 1), at brightness `value` (0..255).
Rgb hue_colour(double hue, double value) {
  const double h = std::fmod(hue, 1.0) * 6.0;
  const double f = h - std::floor(h);
  const double v = value;
  const double low = v * 0.15;
  const double down = v - (v - low) * f;
  const double up = low + (v - low) * f;
  switch (static_cast<int>(h)) {
    case 0:
      return {to_byte(v), to_byte(up), to_byte(low)};
    case 1:
      return {to_byte(down), to_byte(v), to_byte(low)};
    case 2:
      return {to_byte(low), to_byte(v), to_byte(up)};
    case 3:
      return {to_byte(low), to_byte(down), to_byte(v)};
    case 4:
      return {to_byte(up), to_byte(low), to_byte(v)};
    default:
      return {to_byte(v), to_byte(low), to_byte(down)};
  }
}

// Pixels [x0, x1] of row y (clipped to the image).
void fill_span(Image& out, int y, int x0, int x1, Rgb colour) {
  if (y < 0 || y >= out.layout.height) return;
  x0 = std::max(x0, 0);
  x1 = std::min(x1, out.layout.width - 1);
  std::uint8_t* p = out.row(y) + 3 * static_cast<std::ptrdiff_t>(x0);
  for (int x = x0; x <= x1; ++x, p += 3) {
    p[0] = colour.r;
    p[1] = colour.g;
    p[2] = colour.b;
  }
}

int floor_int(double value) {
  return static_cast<int>(std::floor(value));
}

// Pixel centres (x + 0.5, y + 0.5) inside the disc; one sqrt per row.
void draw_disc(Image& out, double cx, double cy, double radius, Rgb colour) {
  const int y0 = std::max(0, floor_int(cy - radius));
  const int y1 = std::min(out.layout.height - 1, floor_int(cy + radius));
  for (int y = y0; y <= y1; ++y) {
    const double dy = y + 0.5 - cy;
    const double rest = radius * radius - dy * dy;
    if (rest < 0) continue;
    const double half = std::sqrt(rest);
    fill_span(out, y, floor_int(cx - half + 0.5), floor_int(cx + half - 0.5), colour);
  }
}

void draw_box(Image& out, double cx, double cy, double half_width, double half_height, Rgb colour) {
  const int y0 = std::max(0, floor_int(cy - half_height + 0.5));
  const int y1 = std::min(out.layout.height - 1, floor_int(cy + half_height - 0.5));
  for (int y = y0; y <= y1; ++y) {
    fill_span(out, y, floor_int(cx - half_width + 0.5), floor_int(cx + half_width - 0.5), colour);
  }
}

// A thick segment with round ends (limbs and torso of the walker).
void draw_capsule(Image& out, double ax, double ay, double bx, double by, double radius, Rgb colour) {
  const int y0 = std::max(0, floor_int(std::min(ay, by) - radius));
  const int y1 = std::min(out.layout.height - 1, floor_int(std::max(ay, by) + radius));
  const int x0 = std::max(0, floor_int(std::min(ax, bx) - radius));
  const int x1 = std::min(out.layout.width - 1, floor_int(std::max(ax, bx) + radius));
  const double dx = bx - ax;
  const double dy = by - ay;
  const double length2 = std::max(dx * dx + dy * dy, 1e-12);
  for (int y = y0; y <= y1; ++y) {
    std::uint8_t* p = out.row(y) + 3 * static_cast<std::ptrdiff_t>(x0);
    for (int x = x0; x <= x1; ++x, p += 3) {
      const double px = x + 0.5 - ax;
      const double py = y + 0.5 - ay;
      const double t = std::clamp((px * dx + py * dy) / length2, 0.0, 1.0);
      const double ex = px - t * dx;
      const double ey = py - t * dy;
      if (ex * ex + ey * ey > radius * radius) continue;
      p[0] = colour.r;
      p[1] = colour.g;
      p[2] = colour.b;
    }
  }
}

// Position of a point bouncing between low and high (a triangle wave), so the
// position at any time is known without simulating the frames before it.
double bounce(double start, double velocity, double seconds, double low, double high) {
  const double span = high - low;
  if (span <= 0) return (low + high) / 2;
  double u = std::fmod(start - low + velocity * seconds, 2 * span);
  if (u < 0) u += 2 * span;
  return low + (u <= span ? u : 2 * span - u);
}

// A still background drawn once; each frame starts as a copy of it.
class BackgroundScene : public SceneRenderer {
 protected:
  BackgroundScene(int width, int height) : width_(width), height_(height) {
    background_.allocate(PlaneLayout{width, height, 3});
  }
  void start_frame(Image& out) const {
    std::memcpy(out.pixels.data(), background_.pixels.data(), std::min(out.pixels.size(), background_.pixels.size()));
  }
  int width_;
  int height_;
  Image background_;
};

class ShapesScene final : public BackgroundScene {
 public:
  ShapesScene(int width, int height, std::uint64_t seed) : BackgroundScene(width, height) {
    SeededRandom random(seed);
    const Rgb corner_a = hue_colour(random.uniform(0, 1), 70);
    const Rgb corner_b = hue_colour(random.uniform(0, 1), 110);
    for (int y = 0; y < height; ++y) {
      for (int x = 0; x < width; ++x) {
        const double t = 0.6 * x / width + 0.4 * y / height;
        const Rgb c = mix(corner_a, corner_b, t);
        std::uint8_t* p = background_.row(y) + 3 * static_cast<std::ptrdiff_t>(x);
        p[0] = c.r;
        p[1] = c.g;
        p[2] = c.b;
      }
    }
    const double unit = std::min(width, height);
    for (Shape& shape : shapes_) {
      shape.disc = random.next() % 2 == 0;
      shape.half_width = unit * random.uniform(0.05, 0.12);
      shape.half_height = shape.disc ? shape.half_width : shape.half_width * random.uniform(0.6, 1.4);
      shape.colour = hue_colour(random.uniform(0, 1), random.uniform(200, 255));
      shape.x = random.uniform(0, width);
      shape.y = random.uniform(0, height);
      const double speed = width * random.uniform(0.15, 0.4);  // per second
      const double angle = random.uniform(0, 2 * std::numbers::pi);
      shape.vx = speed * std::cos(angle);
      shape.vy = speed * std::sin(angle);
    }
  }

  void render(double seconds, Image& out) override {
    start_frame(out);
    for (const Shape& s : shapes_) {
      const double x = bounce(s.x, s.vx, seconds, s.half_width, width_ - s.half_width);
      const double y = bounce(s.y, s.vy, seconds, s.half_height, height_ - s.half_height);
      if (s.disc) {
        draw_disc(out, x, y, s.half_width, s.colour);
      } else {
        draw_box(out, x, y, s.half_width, s.half_height, s.colour);
      }
    }
  }

 private:
  struct Shape {
    bool disc = true;
    double half_width = 0;
    double half_height = 0;
    Rgb colour;
    double x = 0;
    double y = 0;
    double vx = 0;
    double vy = 0;
  };
  std::array<Shape, 5> shapes_;
};

// Proportions are in figure heights; the figure walks at 0.8 of its height
// per second (about a person's pace) with a stride of 0.75 heights.
class WalkerScene final : public BackgroundScene {
 public:
  WalkerScene(int width, int height, std::uint64_t seed) : BackgroundScene(width, height) {
    SeededRandom random(seed);
    floor_y_ = 0.9 * height;
    figure_ = 0.6 * height;
    const Rgb sky_top = hue_colour(random.uniform(0.5, 0.7), 150);
    const Rgb sky_bottom{200, 200, 190};
    const Rgb floor{90, 80, 70};
    for (int y = 0; y < height; ++y) {
      const Rgb c = y < floor_y_ ? mix(sky_top, sky_bottom, y / floor_y_) : floor;
      fill_span(background_, y, 0, width - 1, c);
    }
    // A few still boxes ("furniture") so the background is not trivial.
    for (int k = 0; k < 3; ++k) {
      const double half = figure_ * random.uniform(0.08, 0.2);
      draw_box(background_, random.uniform(0, width), floor_y_ - half, half * random.uniform(0.8, 2.0), half,
               hue_colour(random.uniform(0, 1), 120));
    }
    start_x_ = width * random.uniform(0.1, 0.3);
    shirt_ = hue_colour(random.uniform(0, 0.1), 200);
  }

  void render(double seconds, Image& out) override {
    start_frame(out);
    const double h = figure_;
    const double travelled = 0.8 * h * seconds;
    const double margin = 0.4 * h;  // off-screen run-out before wrapping
    const double span = width_ + 2 * margin;
    const double x = -margin + std::fmod(start_x_ + travelled + margin, span);
    const double phase = 2 * std::numbers::pi * travelled / (0.75 * h);
    const double swing = 0.45 * std::sin(phase);
    const double hip_y = floor_y_ - 0.47 * h + 0.02 * h * std::abs(std::sin(phase));
    const double neck_y = hip_y - 0.30 * h;
    const Rgb trousers{40, 45, 110};
    const Rgb back_trousers{25, 30, 80};
    const Rgb back_shirt = mix(shirt_, Rgb{0, 0, 0}, 0.3);

    const auto leg = [&](double angle, double bend_phase, Rgb colour) {
      // The knee bends while the leg swings forward (foot off the floor).
      const double bend = 0.5 * std::max(0.0, std::cos(bend_phase));
      const double knee_x = x + 0.24 * h * std::sin(angle);
      const double knee_y = hip_y + 0.24 * h * std::cos(angle);
      const double shin = angle - bend;
      draw_capsule(out, x, hip_y, knee_x, knee_y, 0.045 * h, colour);
      draw_capsule(out, knee_x, knee_y, knee_x + 0.23 * h * std::sin(shin), knee_y + 0.23 * h * std::cos(shin),
                   0.04 * h, colour);
    };
    const auto arm = [&](double angle, Rgb colour) {
      const double shoulder_y = neck_y + 0.04 * h;
      draw_capsule(out, x, shoulder_y, x + 0.34 * h * std::sin(angle), shoulder_y + 0.34 * h * std::cos(angle),
                   0.03 * h, colour);
    };
    leg(-swing, phase + std::numbers::pi, back_trousers);
    arm(swing * 0.8, back_shirt);
    draw_capsule(out, x, hip_y, x, neck_y, 0.075 * h, shirt_);
    leg(swing, phase, trousers);
    arm(-swing * 0.8, shirt_);
    draw_disc(out, x, neck_y - 0.1 * h, 0.085 * h, Rgb{225, 185, 150});
  }

 private:
  double floor_y_ = 0;
  double figure_ = 0;
  double start_x_ = 0;
  Rgb shirt_;
};

// Two octaves of value noise in (x, y, t). Per frame each octave's lattice is
// interpolated in time once; per row the lattice rows are blended once; per
// pixel that leaves one lerp per octave and a palette lookup.
class NoiseScene final : public SceneRenderer {
 public:
  NoiseScene(int width, int height, std::uint64_t seed) : seed_(seed) {
    const int base = std::max(4, std::min(width, height) / 5);
    octaves_[0] = make_octave(width, height, base, 0.6f, 0.65f);
    octaves_[1] = make_octave(width, height, std::max(2, base / 2), 1.1f, 0.35f);
    SeededRandom random(seed);
    const double hue = random.uniform(0, 1);
    const Rgb low = hue_colour(hue, 40);
    const Rgb middle = hue_colour(hue + 0.33, 160);
    const Rgb high = hue_colour(hue + 0.5, 250);
    for (int i = 0; i < 256; ++i) {
      const double v = i / 255.0;
      palette_[static_cast<std::size_t>(i)] = v < 0.5 ? mix(low, middle, 2 * v) : mix(middle, high, 2 * v - 1);
    }
  }

  void render(double seconds, Image& out) override {
    for (std::size_t o = 0; o < octaves_.size(); ++o) update_lattice(octaves_[o], seconds, o);
    const int width = out.layout.width;
    for (int y = 0; y < out.layout.height; ++y) {
      for (Octave& octave : octaves_) blend_rows(octave, y);
      const Octave& a = octaves_[0];
      const Octave& b = octaves_[1];
      std::uint8_t* p = out.row(y);
      for (int x = 0; x < width; ++x, p += 3) {
        const auto xa = static_cast<std::size_t>(a.cell_of[static_cast<std::size_t>(x)]);
        const auto xb = static_cast<std::size_t>(b.cell_of[static_cast<std::size_t>(x)]);
        const float va = a.row[xa] + (a.row[xa + 1] - a.row[xa]) * a.weight_of[static_cast<std::size_t>(x)];
        const float vb = b.row[xb] + (b.row[xb + 1] - b.row[xb]) * b.weight_of[static_cast<std::size_t>(x)];
        const float v = a.gain * va + b.gain * vb;
        const Rgb c = palette_[static_cast<std::size_t>(std::clamp(static_cast<int>(v * 255.99f), 0, 255))];
        p[0] = c.r;
        p[1] = c.g;
        p[2] = c.b;
      }
    }
  }

 private:
  struct Octave {
    int cell = 1;
    int columns = 0;  // lattice points across
    int rows = 0;     // lattice points down
    float rate = 1;   // lattice layers per second
    float gain = 1;
    std::vector<int> cell_of;      // per pixel column
    std::vector<float> weight_of;  // per pixel column, smoothstepped
    std::vector<float> lattice;    // rows x columns, at the current time
    std::vector<float> row;        // columns, at the current pixel row
  };

  static float smooth(float t) { return t * t * (3 - 2 * t); }

  static Octave make_octave(int width, int height, int cell, float rate, float gain) {
    Octave octave;
    octave.cell = cell;
    octave.columns = width / cell + 2;
    octave.rows = height / cell + 2;
    octave.rate = rate;
    octave.gain = gain;
    for (int x = 0; x < width; ++x) {
      octave.cell_of.push_back(x / cell);
      octave.weight_of.push_back(smooth((static_cast<float>(x % cell) + 0.5f) / static_cast<float>(cell)));
    }
    octave.lattice.resize(static_cast<std::size_t>(octave.columns) * static_cast<std::size_t>(octave.rows));
    octave.row.resize(static_cast<std::size_t>(octave.columns));
    return octave;
  }

  // A value in [0, 1) for lattice point (i, j) at time layer k.
  [[nodiscard]] float lattice_value(std::int64_t i, std::int64_t j, std::int64_t k, std::size_t octave) const {
    std::uint64_t h = seed_ * 0x9E3779B97F4A7C15ULL;
    h ^= static_cast<std::uint64_t>(i) * 0xC2B2AE3D27D4EB4FULL;
    h ^= static_cast<std::uint64_t>(j) * 0x165667B19E3779F9ULL;
    h ^= static_cast<std::uint64_t>(k) * 0xD6E8FEB86659FD93ULL;
    h ^= static_cast<std::uint64_t>(octave + 1) * 0xFF51AFD7ED558CCDULL;
    h = (h ^ (h >> 33)) * 0xC4CEB9FE1A85EC53ULL;
    h = (h ^ (h >> 29)) * 0xBF58476D1CE4E5B9ULL;
    h ^= h >> 32;
    return static_cast<float>(h >> 40) / 16777216.0f;  // 2^24
  }

  void update_lattice(Octave& octave, double seconds, std::size_t index) const {
    const double layer = seconds * octave.rate;
    const auto k = static_cast<std::int64_t>(std::floor(layer));
    const float t = smooth(static_cast<float>(layer - std::floor(layer)));
    for (int j = 0; j < octave.rows; ++j) {
      for (int i = 0; i < octave.columns; ++i) {
        const float a = lattice_value(i, j, k, index);
        const float b = lattice_value(i, j, k + 1, index);
        octave.lattice[static_cast<std::size_t>(j) * static_cast<std::size_t>(octave.columns) +
                       static_cast<std::size_t>(i)] = a + (b - a) * t;
      }
    }
  }

  static void blend_rows(Octave& octave, int y) {
    const int j = y / octave.cell;
    const float w = smooth((static_cast<float>(y % octave.cell) + 0.5f) / static_cast<float>(octave.cell));
    const auto columns = static_cast<std::size_t>(octave.columns);
    const float* top = octave.lattice.data() + static_cast<std::size_t>(j) * columns;
    const float* bottom = top + columns;
    for (std::size_t i = 0; i < columns; ++i) octave.row[i] = top[i] + (bottom[i] - top[i]) * w;
  }

  std::uint64_t seed_;
  std::array<Octave, 2> octaves_;
  std::array<Rgb, 256> palette_{};
};

}  // namespace

std::unique_ptr<SceneRenderer> make_scene(VirtualScene scene, int width, int height, std::uint64_t seed) {
  switch (scene) {
    case VirtualScene::Shapes:
      return std::make_unique<ShapesScene>(width, height, seed);
    case VirtualScene::Walker:
      return std::make_unique<WalkerScene>(width, height, seed);
    case VirtualScene::Noise:
      return std::make_unique<NoiseScene>(width, height, seed);
  }
  return nullptr;
}

}  // namespace stfx::capture
