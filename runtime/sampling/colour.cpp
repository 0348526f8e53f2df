#include "sampling/colour.h"

#include <algorithm>
#include <cstdint>
#include <cstring>

#include "sampling/kernels_hwy.h"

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

// BT.601 limited-range coefficients of rgb_to_yuv(), 16 fractional bits.
constexpr double kYScale = 219.0 / 255.0;
constexpr double kCScale = 224.0 / 255.0;
constexpr int kYr = fix(0.299 * kYScale), kYg = fix(0.587 * kYScale), kYb = fix(0.114 * kYScale);
constexpr int kUr = fix(-0.168736 * kCScale), kUg = fix(-0.331264 * kCScale), kUb = fix(0.5 * kCScale);
constexpr int kVr = fix(0.5 * kCScale), kVg = fix(-0.418688 * kCScale), kVb = fix(-0.081312 * kCScale);

// Y, U and V of `n` pixels of one row (C channels each; grey is R = G = B),
// each as rgb_to_yuv() gives it, on int32 vectors (sampling/kernels_hwy.h:
// baseline x86-64 has no 32-bit multiply for GCC to vectorise with).
template <int C>
void yuv_of_row(const std::uint8_t* src, int n, std::uint8_t* y, std::uint8_t* u, std::uint8_t* v) {
  // Limited range: Y stays in 16..235 and U, V in 16..240 for every R, G, B,
  // so no clamp is needed (rgb_to_yuv's clamps never act).
  static constexpr std::int32_t kCoefficients[12] = {
      16 * kOne + kHalf, kYr, kYg, kYb, 128 * kOne + kHalf, kUr, kUg, kUb, 128 * kOne + kHalf, kVr, kVg, kVb};
  kernels::yuv_of_pixels(C, src, n, kCoefficients, y, u, v);
}

// Rows of `in` into Y, and each 2x2 block's U and V averaged (the last row
// and column repeat where the size is odd, so every mean is of four), a
// chunk of columns at a time through stack buffers: each pixel converted
// once, nothing allocated.
template <int C>
void interleaved_to_yuv(const Image& in, Frame& out, int threads) {
  constexpr int kChunk = 512;  // pixels, even
  const int w = in.layout.width;
  const int h = in.layout.height;
  Image& py = out.planes[0];
  Image& pu = out.planes[1];
  Image& pv = out.planes[2];
  const int ch = pu.layout.height;
#pragma omp parallel for schedule(static) num_threads(threads) if (threads > 1)
  for (int cj = 0; cj < ch; ++cj) {
    const int rows[2] = {std::min(2 * cj, h - 1), std::min(2 * cj + 1, h - 1)};
    std::uint8_t y_scratch[kChunk];
    std::uint8_t u[2][kChunk];
    std::uint8_t v[2][kChunk];
    for (int x0 = 0; x0 < w; x0 += kChunk) {
      const int n = std::min(kChunk, w - x0);
      for (int k = 0; k < 2; ++k) {
        // A repeated last row is converted again into scratch, not written twice.
        std::uint8_t* y = k == 1 && rows[1] == rows[0] ? y_scratch : py.row(rows[k]) + x0;
        yuv_of_row<C>(in.row(rows[k]) + static_cast<std::ptrdiff_t>(x0) * C, n, y, u[k], v[k]);
      }
      std::uint8_t* du = pu.row(cj) + x0 / 2;
      std::uint8_t* dv = pv.row(cj) + x0 / 2;
      const int pairs = n / 2;
      kernels::mean_of_pairs(u[0], u[1], pairs, du);
      kernels::mean_of_pairs(v[0], v[1], pairs, dv);
      if (n % 2 != 0) {  // only at the row's end: the last column repeats
        const int last = n - 1;
        du[pairs] = static_cast<std::uint8_t>((2 * u[0][last] + 2 * u[1][last] + 2) / 4);
        dv[pairs] = static_cast<std::uint8_t>((2 * v[0][last] + 2 * v[1][last] + 2) / 4);
      }
    }
  }
}

void interleaved_to_yuv(const Image& in, Frame& out, int threads) {
  switch (in.layout.channels) {
    case 1:
      interleaved_to_yuv<1>(in, out, threads);
      break;
    case 2:
      interleaved_to_yuv<2>(in, out, threads);
      break;
    case 3:
      interleaved_to_yuv<3>(in, out, threads);
      break;
    default:
      interleaved_to_yuv<4>(in, out, threads);
      break;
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
  y = clamp_byte((16 * kOne + kYr * r + kYg * g + kYb * b + kHalf) >> 16);
  u = clamp_byte((128 * kOne + kUr * r + kUg * g + kUb * b + kHalf) >> 16);
  v = clamp_byte((128 * kOne + kVr * r + kVg * g + kVb * b + kHalf) >> 16);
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

void convert_frame(const Frame& in, Frame& out, int threads) {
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
    interleaved_to_yuv(in.planes[0], out, threads);
    return;
  }
  interleaved_to_interleaved(in.planes[0], out.planes[0]);
}

}  // namespace stfx
