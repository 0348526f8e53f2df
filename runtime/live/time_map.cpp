#include "live/time_map.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace stfx {
namespace {

// splitmix32-style hash: deterministic lattice values for the noise generator
// (std::uniform_*_distribution differs between standard libraries).
float lattice(std::int32_t x, std::int32_t y, std::uint32_t seed) {
  std::uint32_t h =
      static_cast<std::uint32_t>(x) * 0x8da6b343u ^ static_cast<std::uint32_t>(y) * 0xd8163841u ^ seed * 0xcb1ab31fu;
  h ^= h >> 16;
  h *= 0x7feb352du;
  h ^= h >> 15;
  h *= 0x846ca68bu;
  h ^= h >> 16;
  return static_cast<float>(h >> 8) / 16777215.0f;
}

float value_noise(double x, double y, std::uint32_t seed) {
  const double fx = std::floor(x);
  const double fy = std::floor(y);
  const auto ix = static_cast<std::int32_t>(fx);
  const auto iy = static_cast<std::int32_t>(fy);
  const double sx = (x - fx) * (x - fx) * (3.0 - 2.0 * (x - fx));
  const double sy = (y - fy) * (y - fy) * (3.0 - 2.0 * (y - fy));
  const double top = lattice(ix, iy, seed) + (lattice(ix + 1, iy, seed) - lattice(ix, iy, seed)) * sx;
  const double bottom = lattice(ix, iy + 1, seed) + (lattice(ix + 1, iy + 1, seed) - lattice(ix, iy + 1, seed)) * sx;
  return static_cast<float>(top + (bottom - top) * sy);
}

// The map value at output pixel (x, y) from an image, stretched (bilinear) or
// centred at its own size (outside it: no delay).
double image_value(const GreyMap& map, bool centre, int x, int y, int width, int height, bool& outside) {
  outside = false;
  if (centre) {
    const int mx = x - (width - map.width) / 2;
    const int my = y - (height - map.height) / 2;
    if (mx < 0 || my < 0 || mx >= map.width || my >= map.height) {
      outside = true;
      return 0.0;
    }
    return map.values[static_cast<std::size_t>(my) * map.width + mx];
  }
  const double px = std::clamp((x + 0.5) * map.width / width - 0.5, 0.0, map.width - 1.0);
  const double py = std::clamp((y + 0.5) * map.height / height - 0.5, 0.0, map.height - 1.0);
  const int x0 = static_cast<int>(px);
  const int y0 = static_cast<int>(py);
  const int x1 = std::min(x0 + 1, map.width - 1);
  const int y1 = std::min(y0 + 1, map.height - 1);
  const double ax = px - x0;
  const double ay = py - y0;
  auto at = [&](int xx, int yy) {
    return static_cast<double>(map.values[static_cast<std::size_t>(yy) * map.width + xx]);
  };
  const double top = at(x0, y0) + (at(x1, y0) - at(x0, y0)) * ax;
  const double bottom = at(x0, y1) + (at(x1, y1) - at(x0, y1)) * ax;
  return top + (bottom - top) * ay;
}

enum class Source { Image, Horizontal, Vertical, Radial, Noise, SlitScan };

Source source_of(MapGenerator generator) {
  switch (generator) {
    case MapGenerator::Horizontal:
      return Source::Horizontal;
    case MapGenerator::Vertical:
      return Source::Vertical;
    case MapGenerator::Radial:
      return Source::Radial;
    case MapGenerator::Noise:
      return Source::Noise;
    case MapGenerator::SlitScan:
      return Source::SlitScan;
  }
  return Source::Horizontal;
}

}  // namespace

Result<std::vector<float>> age_fractions(const TimeMapConfig& config, const GreyMap* image, int width, int height,
                                         int capacity) {
  const bool centre = config.fit == MapFit::Centre;
  const MapPolarity polarity = config.polarity;
  if (!config.image.empty() && (image == nullptr || image->width <= 0 || image->height <= 0)) {
    return internal_error("time_map.image " + config.image + " was not loaded");
  }
  const Source source = config.image.empty() ? source_of(config.generator) : Source::Image;
  const double depth = config.depth < 0 ? capacity - 1 : config.depth;
  std::vector<float> out(static_cast<std::size_t>(width) * height);
  const double cx = width / 2.0;
  const double cy = height / 2.0;
  const double corner = std::hypot(cx, cy);
  const double feature = std::max(1.0, config.noise_scale * width);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      double v = 0.0;
      bool no_delay = false;
      switch (source) {
        case Source::Image:
          v = image_value(*image, centre, x, y, width, height, no_delay);
          break;
        case Source::Horizontal:
          v = (x + 0.5) / width;
          break;
        case Source::Vertical:
          v = (y + 0.5) / height;
          break;
        case Source::Radial:
          v = 1.0 - std::hypot(x + 0.5 - cx, y + 0.5 - cy) / corner;
          break;
        case Source::Noise:
          v = value_noise(x / feature, y / feature, config.seed);
          break;
        case Source::SlitScan: {  // column c is c frames old (of `depth`)
          const int columns = (width + config.slit_width - 1) / config.slit_width;
          const int c = columns - 1 - x / config.slit_width;
          v = depth > 0 ? 1.0 - std::min(1.0, c / depth) : 1.0;
          break;
        }
      }
      v = std::clamp(v, 0.0, 1.0);
      if (config.invert) v = 1.0 - v;
      double a = 0.0;
      switch (polarity) {
        case MapPolarity::BlackOldest:
          a = 1.0 - v;
          break;
        case MapPolarity::WhiteOldest:
          a = v;
          break;
        case MapPolarity::GreyNow:
          a = std::clamp((128.0 / 255.0 - v) / (128.0 / 255.0), 0.0, 1.0);
          break;
      }
      out[static_cast<std::size_t>(y) * width + x] = no_delay ? 0.0f : static_cast<float>(a);
    }
  }
  return out;
}

Result<std::unique_ptr<TimeMapEffect>> TimeMapEffect::create(const TimeMapConfig& config, const GreyMap* image,
                                                             int width, int height, int capacity) {
  auto fractions = age_fractions(config, image, width, height, capacity);
  if (!fractions) return fractions.error();
  auto effect = std::make_unique<TimeMapEffect>();
  effect->fraction_ = std::move(fractions.value());
  effect->width_ = width;
  effect->height_ = height;
  effect->depth_ = config.depth < 0 ? capacity - 1 : config.depth;
  effect->gain_ = config.gain;
  effect->offset_ = config.offset;
  effect->shutter_ = std::max(1, config.shutter);
  return effect;
}

double* TimeMapEffect::param(const std::string& name) {
  if (name == "gain") return &gain_;
  if (name == "offset") return &offset_;
  if (name == "depth") return &depth_;
  return nullptr;
}

Result<void> TimeMapEffect::render(const RenderContext& ctx, Frame& out) {
  const auto scale = static_cast<float>(gain_ * depth_);
  const auto offset = static_cast<float>(offset_);
  return ctx.renderer.sample_delays({fraction_.data(), scale, offset, shutter_, ctx.threads}, out.planes[0]);
}

}  // namespace stfx
