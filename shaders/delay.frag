#version 300 es
// Every output pixel at its own age: the GPU twin of runtime/live/
// delay_sampler.cpp (the time map and Liquid Time), bit for bit.
//
// The delay map (one float per output pixel) gives age d = map * scale +
// offset frames (0 = newest). As on the CPU it becomes 1/256 frame fixed point
// q = int(d * 256 + 0.5) clamped to [0, max_age * 256] (NaN and negative: 0),
// then everything is integer: frame f = q >> 8 and the one older, weight
// w = q & 255, blended (a * (256 - w) + b * w + 128) >> 8, or with a shutter
// of K frames the mean of K such pairs at ages f, f + 1, ... (clamped), with
// the sum rounded once as shutter_pixel() does. Ages beyond the frames held
// read the oldest frame held (the CPU's clamped age table).
precision highp float;
precision highp int;
precision highp sampler2D;
precision highp usampler2DArray;

uniform usampler2DArray u_volume;  // one layer per ring slot (as resample.frag)
uniform sampler2D u_map;           // R32F, the output's width x height
uniform float u_scale;
uniform float u_offset;
uniform int u_max_age;   // capacity - 1: the CPU's clamp of q
uniform int u_depth;     // frames held, >= 1
uniform int u_capacity;  // layers in the ring
uniform int u_head;      // layer the next push writes
uniform int u_shutter;   // 1..64
uniform uint u_zero;     // always 0: see exact()

out vec4 o_colour;

// GLSL ES 3.00 has no `precise`: a compiler may fuse a * b + c into one fma,
// rounded once where the CPU rounds twice, which moves q by one at ties. An
// XOR with a uniform it cannot see is zero keeps each rounded value as is.
float exact(float v) {
  return uintBitsToFloat(floatBitsToUint(v) ^ u_zero);
}

// The CPU's fixed_delays() for one pixel.
int fixed_delay(float map_value) {
  float product = exact(map_value * u_scale);
  float age = exact(product + u_offset);
  float d = exact(age * 256.0) + 0.5;  // * 256 is exact: one rounding, as on the CPU
  if ((floatBitsToUint(d) & 0x7FFFFFFFu) > 0x7F800000u) return 0;  // NaN, whatever the compiler does with it
  if (!(d > 0.5)) return 0;
  if (!(d < float(u_max_age) * 256.0)) return u_max_age * 256;
  return int(d);  // truncation of a positive value
}

// Age (0 = newest, clamped to the frames held) -> ring layer: t = depth - 1 -
// age in resample.frag's time order.
int layer_of_age(int age) {
  int t = u_depth - 1 - min(age, u_depth - 1);
  int oldest = (u_head - u_depth + u_capacity) % u_capacity;
  return (oldest + t) % u_capacity;
}

uvec3 frame_at(ivec2 pixel, int age) {
  return texelFetch(u_volume, ivec3(pixel, layer_of_age(age)), 0).rgb;
}

void main() {
  ivec2 pixel = ivec2(gl_FragCoord.xy);  // row j of the framebuffer is output row j
  int q = fixed_delay(texelFetch(u_map, pixel, 0).r);
  int f = q >> 8;
  uint w = uint(q & 255);
  uvec3 sum = uvec3(0u);
  for (int k = 0; k < 64; ++k) {
    if (k >= u_shutter) break;
    int f0 = min(f + k, u_max_age);
    uvec3 a = frame_at(pixel, f0);
    uvec3 b = w == 0u ? a : frame_at(pixel, min(f0 + 1, u_max_age));
    sum += a * (256u - w) + b * w;
  }
  uint n = uint(u_shutter);
  uvec3 value = n == 1u ? (sum + 128u) >> 8u : (sum + 128u * n) / (256u * n);
  // k / 255 converts back to exactly k in the RGBA8 framebuffer (round to nearest).
  o_colour = vec4(vec3(value), 255.0) / 255.0;
}
