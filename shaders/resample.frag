#version 300 es
// Samples the STV on a plane: the GPU twin of runtime/sampling/resampler.cpp.
//
// Positions are 32.32 fixed point (the CPU kernels' own representation),
// carried as uvec2(low word, high word) of a two's-complement 64-bit value:
// GLSL ES 3.00 has no doubles and float has only 24 bits, which at x ~ 1280
// would round the sample point to 1e-4 voxel and move nearest neighbours.
// The CPU side sends, per output row, the plan
// the CPU resampler follows (backends/gles/row_plan.h): the inside range
// [first, last] (everything else is background) and the base of each part
// (double-evaluated border, fixed-point kernel interior); the shader only
// adds i * step, so voxel indices match the CPU and, in the kernel part,
// the weights too (elsewhere fractions keep 24 bits).
// Cubic (Catmull-Rom, Keys a = -0.5) follows the CPU's two paths: the SIMD
// kernel part (plan [a, b], RGB(A) only) filters x with 14-bit integer
// weights and sums y and t in the kernels' order; the rest uses float weights
// in the generic path's order. Float rounding may still differ (one level).
// Linear's kernel part is the CPU kernels' integer blend, exactly; its
// border parts the generic path's float blend.
// Surfaces (u_points): each pixel's point comes from a texture of 16.16
// fixed-point (x, y, t) (runtime/geometry/surface_grid.h), INT_MIN in x for
// none; a point inside the kernels' interior (u_interior_lo/hi, in the same
// units, as sampling/surface_resampler.cpp decides it) takes the kernel
// part's arithmetic, any other inside the volume the border parts'.
precision highp float;
precision highp int;
precision highp usampler2D;
precision highp usampler2DArray;
precision highp isampler2D;

uniform usampler2DArray u_volume;  // one layer per ring slot
uniform usampler2D u_rows;         // kRowTexels texels per output row (row_plan.h)
uniform uvec3 u_step_lo;           // 32.32 step per output pixel (plane.u)
uniform uvec3 u_step_hi;
uniform ivec3 u_size;              // width, height, capacity (the ring's t extent, as the CPU's)
uniform int u_held;                // frames held: t below capacity - held reads the oldest held
uniform int u_capacity;            // layers in the ring
uniform int u_head;                // layer the next push writes
uniform bool u_linear;             // else nearest (or cubic)
uniform bool u_cubic;
uniform vec4 u_background;         // 0..255 per channel
uniform bool u_points;             // a surface: points from u_point_grid, not a plane's rows
uniform isampler2D u_point_grid;   // (x, y, t) in 16.16 fixed point per output pixel
uniform ivec3 u_interior_lo;       // the kernels' interior, 16.16 (inclusive)
uniform ivec3 u_interior_hi;

out vec4 o_colour;

uvec2 add64(uvec2 a, uvec2 b) {
  uint lo = a.x + b.x;
  return uvec2(lo, a.y + b.y + (lo < a.x ? 1u : 0u));
}

// i * d for 0 <= i < 2^16 (outputs are at most GL_MAX_TEXTURE_SIZE wide): the
// low word is split in 16-bit halves so no partial product overflows 32 bits.
uvec2 mul64(uint i, uvec2 d) {
  uint p0 = i * (d.x & 0xFFFFu);
  uint p1 = i * (d.x >> 16);
  uint lo = p0 + (p1 << 16);
  uint hi = (p1 >> 16) + (lo < p0 ? 1u : 0u) + i * d.y;
  return uvec2(lo, hi);
}

int whole(uvec2 p) {
  return int(p.y);  // floor: the high word of a two's-complement value
}

float fraction(uvec2 p) {
  return float(p.x >> 8) * (1.0 / 16777216.0);  // 24 bits: all a float holds
}

int layer_of(int t) {
  int first = u_size.z - u_held;  // t of the oldest frame held
  int oldest = (u_head - u_held + u_capacity) % u_capacity;
  return (oldest + max(t, first) - first) % u_capacity;
}

vec4 voxel(int x, int y, int layer) {
  return vec4(texelFetch(u_volume, ivec3(x, y, layer), 0));
}

// Keys a = -0.5 weights of the taps at -1, 0, 1, 2 (runtime/sampling/cubic_weights.h).
vec4 cubic_weights(float f) {
  float f2 = f * f;
  float f3 = f2 * f;
  return vec4(-0.5 * f3 + f2 - 0.5 * f, 1.5 * f3 - 2.5 * f2 + 1.0, -1.5 * f3 + 2.0 * f2 + 0.5 * f,
              0.5 * f3 - 0.5 * f2);
}

int round_to_int(float v) {
  return int(v + (v >= 0.0 ? 0.5 : -0.5));  // truncation toward zero, as the CPU's cast
}

// The kernels' cubic_weights_fixed(): 14 bits, summing to exactly 1 << 14.
ivec4 cubic_weights_fixed(float f) {
  float f2 = f * f;
  float f3 = f2 * f;
  const float s = 16384.0;
  int w0 = round_to_int((-0.5 * f3 + f2 - 0.5 * f) * s);
  int w2 = round_to_int((-1.5 * f3 + 2.0 * f2 + 0.5 * f) * s);
  int w3 = round_to_int((0.5 * f3 - 0.5 * f2) * s);
  return ivec4(w0, 16384 - w0 - w2 - w3, w2, w3);
}

// 4x4x4 taps around p0 (clamped to the volume), weights per axis.
vec4 cubic(ivec3 p0, vec3 f, bool kernel) {
  ivec3 last = u_size - 1;
  vec4 wy = cubic_weights(f.y);
  vec4 wt = cubic_weights(f.z);
  int xs[4];
  int ys[4];
  int layers[4];
  for (int k = 0; k < 4; ++k) {
    xs[k] = clamp(p0.x - 1 + k, 0, last.x);
    ys[k] = clamp(p0.y - 1 + k, 0, last.y);
    layers[k] = layer_of(clamp(p0.z - 1 + k, 0, last.z));
  }
  if (kernel) {
    ivec4 wx = cubic_weights_fixed(f.x);
    vec4 s[4];
    for (int kt = 0; kt < 4; ++kt) {
      vec4 r[4];
      for (int ky = 0; ky < 4; ++ky) {
        ivec4 line = ivec4(texelFetch(u_volume, ivec3(xs[0], ys[ky], layers[kt]), 0)) * wx.x +
                     ivec4(texelFetch(u_volume, ivec3(xs[1], ys[ky], layers[kt]), 0)) * wx.y +
                     ivec4(texelFetch(u_volume, ivec3(xs[2], ys[ky], layers[kt]), 0)) * wx.z +
                     ivec4(texelFetch(u_volume, ivec3(xs[3], ys[ky], layers[kt]), 0)) * wx.w;
        r[ky] = vec4(line) * wy[ky];
      }
      s[kt] = ((r[0] + r[1]) + (r[2] + r[3])) * wt[kt];
    }
    return ((s[0] + s[1]) + (s[2] + s[3])) * (1.0 / 16384.0);
  }
  vec4 wx = cubic_weights(f.x);
  vec4 sum = vec4(0.0);
  for (int kt = 0; kt < 4; ++kt) {
    vec4 plane_sum = vec4(0.0);
    for (int ky = 0; ky < 4; ++ky) {
      vec4 line = voxel(xs[0], ys[ky], layers[kt]) * wx.x + voxel(xs[1], ys[ky], layers[kt]) * wx.y +
                  voxel(xs[2], ys[ky], layers[kt]) * wx.z + voxel(xs[3], ys[ky], layers[kt]) * wx.w;
      plane_sum += line * wy[ky];
    }
    sum += plane_sum * wt[kt];
  }
  return sum;
}

// p + (q - p) w / 2^15 rounded half up (the CPU's lerp15; >> on a negative
// int extends the sign in GLSL ES 3.00, as in C++20).
ivec4 lerp15(ivec4 p, ivec4 q, int w) {
  return p + (((q - p) * w + 16384) >> 15);
}

// One tap row filtered along x: (left (2^14 - w) + right w + 64) >> 7.
ivec4 along_x(int x0, int x1, int y, int layer, int wx) {
  ivec4 left = ivec4(texelFetch(u_volume, ivec3(x0, y, layer), 0));
  ivec4 right = ivec4(texelFetch(u_volume, ivec3(x1, y, layer), 0));
  return (left * (16384 - wx) + right * wx + 64) >> 7;
}

// Linear in the kernels' integers, taps a (low corner) and b (high corner).
ivec4 linear_fixed(ivec3 a, ivec3 b, int near_layer, int far_layer, int wx, int wy, int wt) {
  ivec4 near_plane = lerp15(along_x(a.x, b.x, a.y, near_layer, wx), along_x(a.x, b.x, b.y, near_layer, wx), wy);
  ivec4 far_plane = lerp15(along_x(a.x, b.x, a.y, far_layer, wx), along_x(a.x, b.x, b.y, far_layer, wx), wy);
  return (lerp15(near_plane, far_plane, wt) + 64) >> 7;
}

// A 16.16 coordinate as the 32.32 (low word, high word) the plane path walks.
uvec2 from_grid(int v) {
  return uvec2(uint(v) << 16, uint(v >> 16));
}

void main() {
  ivec2 pixel = ivec2(gl_FragCoord.xy);  // (i, j); row j of the framebuffer is output row j
  int base;
  uvec2 px;
  uvec2 py;
  uvec2 pt;
  if (u_points) {
    ivec3 p = texelFetch(u_point_grid, pixel, 0).xyz;
    // Inside the volume with VTK's 2^-17 tolerance: in 16.16 units exactly
    // -0.5 .. size - 0.5 (the tolerance is half a unit).
    ivec3 outer = u_size * 65536 - 32768;
    if (p.x == int(0x80000000u) || any(lessThan(p, ivec3(-32768))) || any(greaterThan(p, outer))) {
      o_colour = u_background / 255.0;
      return;
    }
    base = all(greaterThanEqual(p, u_interior_lo)) && all(lessThanEqual(p, u_interior_hi)) ? 3 : 1;
    px = from_grid(p.x);
    py = from_grid(p.y);
    pt = from_grid(p.z);
  } else {
    ivec4 plan = ivec4(texelFetch(u_rows, ivec2(0, pixel.y), 0));  // first, last, a, b
    if (pixel.x < plan.x || pixel.x > plan.y) {
      o_colour = u_background / 255.0;
      return;
    }
    // Left border, kernel interior, right border: each part's own base.
    base = pixel.x < plan.z ? 1 : (pixel.x <= plan.w ? 3 : 5);
    uvec4 start_xy = texelFetch(u_rows, ivec2(base, pixel.y), 0);
    uvec4 start_t = texelFetch(u_rows, ivec2(base + 1, pixel.y), 0);
    uint i = uint(pixel.x);
    px = add64(start_xy.xy, mul64(i, uvec2(u_step_lo.x, u_step_hi.x)));
    py = add64(start_xy.zw, mul64(i, uvec2(u_step_lo.y, u_step_hi.y)));
    pt = add64(start_t.xy, mul64(i, uvec2(u_step_lo.z, u_step_hi.z)));
  }

  ivec3 last = u_size - 1;
  vec4 value;
  if (u_cubic) {
    ivec3 p0 = ivec3(whole(px), whole(py), whole(pt));
    vec3 f = vec3(fraction(px), fraction(py), fraction(pt));
    value = clamp(floor(cubic(p0, f, base == 3) + 0.5), 0.0, 255.0);
  } else if (!u_linear) {
    const uvec2 half_voxel = uvec2(0x80000000u, 0u);  // floor(p + 0.5)
    ivec3 n = clamp(ivec3(whole(add64(px, half_voxel)), whole(add64(py, half_voxel)), whole(add64(pt, half_voxel))),
                    ivec3(0), last);
    value = voxel(n.x, n.y, layer_of(n.z));
  } else {
    ivec3 p0 = ivec3(whole(px), whole(py), whole(pt));
    vec3 f = vec3(fraction(px), fraction(py), fraction(pt));
    ivec3 a = clamp(p0, ivec3(0), last);
    ivec3 b = clamp(p0 + 1, ivec3(0), last);
    int near_layer = layer_of(a.z);
    int far_layer = layer_of(b.z);
    if (base == 3) {
      // The CPU kernels' integer blend (runtime/sampling/kernels_fixed.h):
      // x with the 14-bit weights to 8.7 fixed point, y and t by lerp15.
      int wx = int(px.x >> 18);
      int wy = int(py.x >> 17);
      int wt = int(pt.x >> 17);
      value = vec4(linear_fixed(a, b, near_layer, far_layer, wx, wy, wt));
      o_colour = value / 255.0;
      return;
    }
    // Same order of operations as the CPU's generic path (x, then y, then t).
    vec4 n00 = voxel(a.x, a.y, near_layer);
    vec4 n10 = voxel(b.x, a.y, near_layer);
    vec4 n01 = voxel(a.x, b.y, near_layer);
    vec4 n11 = voxel(b.x, b.y, near_layer);
    vec4 f00 = voxel(a.x, a.y, far_layer);
    vec4 f10 = voxel(b.x, a.y, far_layer);
    vec4 f01 = voxel(a.x, b.y, far_layer);
    vec4 f11 = voxel(b.x, b.y, far_layer);
    vec4 near_top = n00 + (n10 - n00) * f.x;
    vec4 near_bottom = n01 + (n11 - n01) * f.x;
    vec4 far_top = f00 + (f10 - f00) * f.x;
    vec4 far_bottom = f01 + (f11 - f01) * f.x;
    vec4 near_plane = near_top + (near_bottom - near_top) * f.y;
    vec4 far_plane = far_top + (far_bottom - far_top) * f.y;
    value = clamp(floor(near_plane + (far_plane - near_plane) * f.z + 0.5), 0.0, 255.0);
  }
  // k / 255 converts back to exactly k in the RGBA8 framebuffer (round to nearest).
  o_colour = value / 255.0;
}
