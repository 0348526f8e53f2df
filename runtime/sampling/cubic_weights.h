// Keys cubic convolution weights with a = -0.5 (Catmull-Rom, VTK's cubic),
// for the four taps at offsets -1, 0, 1, 2 of a fraction f in [0, 1). Shared
// by the generic resampler and the SIMD kernels.
#pragma once

namespace stfx {

inline void cubic_weights(float f, float w[4]) {
  const float f2 = f * f;
  const float f3 = f2 * f;
  w[0] = -0.5f * f3 + f2 - 0.5f * f;
  w[1] = 1.5f * f3 - 2.5f * f2 + 1.f;
  w[2] = -1.5f * f3 + 2.f * f2 + 0.5f * f;
  w[3] = 0.5f * f3 - 0.5f * f2;
}

}  // namespace stfx
