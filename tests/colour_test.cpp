// RGB (and grey, grey+alpha, RGBA) to YUV 4:2:0, the conversion every .y4m,
// .yuv and video output of an RGB input goes through: each Y is
// rgb_to_yuv()'s, each U and V the rounded mean of its 2x2 block's (the last
// row and column counted twice where the size is odd), on sizes that leave
// partial vectors and chunks, with any thread count, on every SIMD target
// this CPU runs.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <string>
#include <tuple>
#include <vector>

#include "sampling/colour.h"
#include "sampling/resampler.h"

namespace stfx {
namespace {

TEST(Colour, InterleavedToYuvIsEveryPixelsRgbToYuvAndTheBlockMeans) {
  for (const auto& [w, h] : {std::tuple{1, 1}, {3, 5}, {17, 2}, {1031, 7}, {1280, 4}, {2, 9}}) {
    for (const int channels : {1, 2, 3, 4}) {
      Frame in;
      in.allocate({w, h, model_for_channels(channels)});
      std::uint32_t state = static_cast<std::uint32_t>(w * 131 + h * 7 + channels);
      for (auto& byte : in.planes[0].pixels) {
        state = state * 1664525u + 1013904223u;
        byte = static_cast<std::uint8_t>(state >> 24);
      }
      // The reference: rgb_to_yuv per pixel (grey: R = G = B).
      std::vector<std::uint8_t> y(static_cast<std::size_t>(w) * h), u(y.size()), v(y.size());
      for (int j = 0; j < h; ++j) {
        for (int i = 0; i < w; ++i) {
          const std::uint8_t* p = in.planes[0].row(j) + static_cast<std::size_t>(i) * channels;
          const std::uint8_t rgb[3] = {p[0], channels >= 3 ? p[1] : p[0], channels >= 3 ? p[2] : p[0]};
          const std::size_t k = static_cast<std::size_t>(j) * w + i;
          rgb_to_yuv(rgb, y[k], u[k], v[k]);
        }
      }
      for (const std::string& target : portable_kernel_targets()) {
        use_portable_kernel_target(target);
        for (const int threads : {1, 2, 3}) {
          Frame out;
          out.allocate({w, h, ColourModel::Yuv420});
          convert_frame(in, out, threads);
          ASSERT_EQ(out.planes[0].pixels, y) << w << "x" << h << ", " << channels << " channels, " << target;
          const int cw = (w + 1) / 2;
          const int ch = (h + 1) / 2;
          for (int cj = 0; cj < ch; ++cj) {
            for (int ci = 0; ci < cw; ++ci) {
              int su = 0;
              int sv = 0;
              for (int dj = 0; dj < 2; ++dj) {
                for (int di = 0; di < 2; ++di) {
                  const std::size_t k =
                      static_cast<std::size_t>(std::min(2 * cj + dj, h - 1)) * w + std::min(2 * ci + di, w - 1);
                  su += u[k];
                  sv += v[k];
                }
              }
              ASSERT_EQ(out.planes[1].row(cj)[ci], (su + 2) / 4) << w << "x" << h << " U at " << ci << "," << cj;
              ASSERT_EQ(out.planes[2].row(cj)[ci], (sv + 2) / 4) << w << "x" << h << " V at " << ci << "," << cj;
            }
          }
        }
      }
    }
  }
  use_portable_kernel_target("");
}

}  // namespace
}  // namespace stfx
