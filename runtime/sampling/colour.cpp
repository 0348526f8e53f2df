#include "sampling/colour.h"

#include <algorithm>
#include <cstring>

namespace stfx {

namespace {

inline std::uint8_t clamp_byte(int v) {
  return static_cast<std::uint8_t>(v < 0 ? 0 : (v > 255 ? 255 : v));
}

// Fixed point, 16 fractional bits, rounded.
constexpr int kOne = 1 << 16;
constexpr int kHalf = 1 << 15;
constexpr int fix(double v) {
  return static_cast<int>(v * kOne + (v >= 0 ? 0.5 : -0.5));
}

// The grey level (full range) of an interleaved pixel with `channels` channels.
inline std::uint8_t grey_of(const std::uint8_t* p, int channels) {
  return channels >= 3 ? rgb_to_grey(p) : p[0];
}

inline void rgb_of(const std::uint8_t* p, int channels, std::uint8_t* rgb) {
  if (channels >= 3) {
    rgb[0] = p[0];
    rgb[1] = p[1];
    rgb[2] = p[2];
  } else {
    rgb[0] = rgb[1] = rgb[2] = p[0];
  }
}

inline std::uint8_t alpha_of(const std::uint8_t* p, int channels) {
  if (channels == 4) return p[3];
  if (channels == 2) return p[1];
  return 255;
}

void interleaved_to_interleaved(const Image& in, Image& out) {
  const int ci = in.layout.channels;
  const int co = out.layout.channels;
  const std::size_t count = static_cast<std::size_t>(in.layout.width) * in.layout.height;
  const std::uint8_t* src = in.pixels.data();
  std::uint8_t* dst = out.pixels.data();
  for (std::size_t k = 0; k < count; ++k, src += ci, dst += co) {
    if (co <= 2) {
      dst[0] = grey_of(src, ci);
    } else {
      rgb_of(src, ci, dst);
    }
    if (co == 2) dst[1] = alpha_of(src, ci);
    if (co == 4) dst[3] = alpha_of(src, ci);
  }
}

void interleaved_to_yuv(const Image& in, Frame& out) {
  const int ci = in.layout.channels;
  const int w = in.layout.width;
  const int h = in.layout.height;
  Image& py = out.planes[0];
  Image& pu = out.planes[1];
  Image& pv = out.planes[2];
  for (int j = 0; j < h; ++j) {
    const std::uint8_t* src = in.row(j);
    std::uint8_t* dy = py.row(j);
    for (int i = 0; i < w; ++i) {
      std::uint8_t rgb[3];
      rgb_of(src + static_cast<std::size_t>(i) * ci, ci, rgb);
      std::uint8_t u = 0;
      std::uint8_t v = 0;
      rgb_to_yuv(rgb, dy[i], u, v);
    }
  }
  const int cw = pu.layout.width;
  const int ch = pu.layout.height;
  for (int cj = 0; cj < ch; ++cj) {
    for (int ci2 = 0; ci2 < cw; ++ci2) {
      int su = 0;
      int sv = 0;
      int n = 0;
      for (int dj = 0; dj < 2; ++dj) {
        const int j = std::min(2 * cj + dj, h - 1);
        for (int di = 0; di < 2; ++di) {
          const int i = std::min(2 * ci2 + di, w - 1);
          std::uint8_t rgb[3];
          rgb_of(in.row(j) + static_cast<std::size_t>(i) * ci, ci, rgb);
          std::uint8_t y = 0;
          std::uint8_t u = 0;
          std::uint8_t v = 0;
          rgb_to_yuv(rgb, y, u, v);
          su += u;
          sv += v;
          ++n;
        }
      }
      pu.row(cj)[ci2] = static_cast<std::uint8_t>((su + n / 2) / n);
      pv.row(cj)[ci2] = static_cast<std::uint8_t>((sv + n / 2) / n);
    }
  }
}

void yuv_to_interleaved(const Frame& in, Image& out) {
  const int co = out.layout.channels;
  const int w = out.layout.width;
  const int h = out.layout.height;
  for (int j = 0; j < h; ++j) {
    const std::uint8_t* y = in.planes[0].row(j);
    const std::uint8_t* u = in.planes[1].row(j / 2);
    const std::uint8_t* v = in.planes[2].row(j / 2);
    std::uint8_t* dst = out.row(j);
    for (int i = 0; i < w; ++i, dst += co) {
      if (co <= 2) {
        dst[0] = y_to_grey(y[i]);
        if (co == 2) dst[1] = 255;
      } else {
        yuv_to_rgb(y[i], u[i / 2], v[i / 2], dst);
        if (co == 4) dst[3] = 255;
      }
    }
  }
}

}  // namespace

void yuv_to_rgb(std::uint8_t y, std::uint8_t u, std::uint8_t v, std::uint8_t* rgb) {
  const int c = (y - 16) * fix(255.0 / 219.0);
  const int d = u - 128;
  const int e = v - 128;
  rgb[0] = clamp_byte((c + fix(1.402 * 255.0 / 224.0) * e + kHalf) >> 16);
  rgb[1] = clamp_byte((c - fix(0.344136 * 255.0 / 224.0) * d - fix(0.714136 * 255.0 / 224.0) * e + kHalf) >> 16);
  rgb[2] = clamp_byte((c + fix(1.772 * 255.0 / 224.0) * d + kHalf) >> 16);
}

void rgb_to_yuv(const std::uint8_t* rgb, std::uint8_t& y, std::uint8_t& u, std::uint8_t& v) {
  const int r = rgb[0];
  const int g = rgb[1];
  const int b = rgb[2];
  constexpr double ys = 219.0 / 255.0;
  constexpr double cs = 224.0 / 255.0;
  y = clamp_byte((16 * kOne + fix(0.299 * ys) * r + fix(0.587 * ys) * g + fix(0.114 * ys) * b + kHalf) >> 16);
  u = clamp_byte((128 * kOne + fix(-0.168736 * cs) * r + fix(-0.331264 * cs) * g + fix(0.5 * cs) * b + kHalf) >> 16);
  v = clamp_byte((128 * kOne + fix(0.5 * cs) * r + fix(-0.418688 * cs) * g + fix(-0.081312 * cs) * b + kHalf) >> 16);
}

std::uint8_t rgb_to_grey(const std::uint8_t* rgb) {
  return clamp_byte((fix(0.299) * rgb[0] + fix(0.587) * rgb[1] + fix(0.114) * rgb[2] + kHalf) >> 16);
}

std::uint8_t grey_to_y(std::uint8_t grey) {
  return clamp_byte((16 * kOne + fix(219.0 / 255.0) * grey + kHalf) >> 16);
}

std::uint8_t y_to_grey(std::uint8_t y) {
  return clamp_byte(((y - 16) * fix(255.0 / 219.0) + kHalf) >> 16);
}

void yuv_planes_to_rgb(const std::uint8_t* y, const std::uint8_t* u, const std::uint8_t* v, std::uint8_t* out,
                       int count, int channels) {
  for (int i = 0; i < count; ++i, out += channels) {
    yuv_to_rgb(y[i], u[i], v[i], out);
    if (channels == 4) out[3] = 255;
  }
}

void convert_frame(const Frame& in, Frame& out) {
  const ColourModel from = in.format.model;
  const ColourModel to = out.format.model;
  if (from == to) {
    for (int p = 0; p < in.format.plane_count(); ++p) {
      const auto& src = in.planes[static_cast<std::size_t>(p)].pixels;
      std::memcpy(out.planes[static_cast<std::size_t>(p)].pixels.data(), src.data(), src.size());
    }
    return;
  }
  if (from == ColourModel::Yuv420) {
    if (to == ColourModel::Grey) {
      // Luma only: keep the samples as they are (no range round trip) would
      // differ from image outputs; expand to full range like every grey.
      const auto& y = in.planes[0].pixels;
      auto& g = out.planes[0].pixels;
      for (std::size_t k = 0; k < y.size(); ++k) g[k] = y_to_grey(y[k]);
      return;
    }
    yuv_to_interleaved(in, out.planes[0]);
    return;
  }
  if (to == ColourModel::Yuv420) {
    interleaved_to_yuv(in.planes[0], out);
    return;
  }
  interleaved_to_interleaved(in.planes[0], out.planes[0]);
}

}  // namespace stfx
