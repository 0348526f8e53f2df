#version 300 es
// Volume views (runtime/view/view.h): the GPU twin of backends/software/
// ray_caster.cpp, one ray per pixel.
//
// The ray of pixel (i, j) comes from the ViewGeometry (uniforms): the point
// at image position (i + 0.5, j + 0.5) on the plane through the volume's
// centre, and either the view direction (orthographic) or the direction from
// the eye (perspective). As on the CPU it is clipped to the box [-0.5,
// dim - 0.5] and sampled at parameters anchor + k * step, anchor = dot(-o, d)
// (the plane through voxel (0, 0, 0)), k in [k0, k1] inside the box, so the
// default camera samples exactly at voxel centres. Samples are trilinear with
// the position clamped to the voxel centres, fetched with texelFetch from the
// integer ring (t -> layer as resample.frag) and interpolated x, then y, then
// t, as the CPU does. Composite: front to back, alpha and colour ramp from
// the 256-entry table, stop at alpha >= 0.99; MIP / MinIP: the maximum /
// minimum (per channel with u_color); Iso: the first sample with luminance
// >= iso, refined between it and the one before, shaded by the
// central-difference gradient (Lambert + Phong, headlight).
//
// The CPU side passes thresholds already rounded to the float that gives the
// CPU's double comparison (u_low: the smallest float >= the bound, ...).
precision highp float;
precision highp int;
precision highp usampler2DArray;
precision highp sampler2D;

uniform usampler2DArray u_volume;  // one layer per ring slot
uniform sampler2D u_table;         // 256 x 1 RGBA32F: colour ramp (0..255), alpha per step
uniform ivec3 u_size;              // width, height, frames held
uniform int u_capacity;            // layers in the ring
uniform int u_head;                // layer the next push writes
uniform bool u_rgb;                // 3 or 4 channels (else channel 0 is the value)
uniform bool u_color;              // colour from the voxels (with u_rgb)
uniform int u_mode;                // 0 composite, 1 MIP, 2 MinIP, 3 iso
uniform vec2 u_view;               // view width, height in pixels
uniform vec3 u_centre;             // ViewGeometry
uniform vec3 u_right;
uniform vec3 u_down;
uniform vec3 u_forward;
uniform float u_spacing;
uniform bool u_perspective;
uniform vec3 u_eye;
uniform float u_step;
uniform float u_low;       // threshold window, as floats (see above)
uniform float u_high;
uniform float u_iso_hit;   // the smallest float >= iso: a hit is lum >= u_iso_hit
uniform float u_iso;       // iso itself, for the refinement
uniform vec3 u_background; // 0..255
uniform uint u_zero;       // always 0: see exact()

out vec4 o_colour;

const float kOpaque = 0.99;

// GLSL ES 3.00 has no `precise`: a compiler may fuse a * b + c into one fma
// where the CPU rounds twice. An XOR with a uniform it cannot see is zero
// keeps a rounded product as is (the luminance of voxel centres is then the
// CPU's to the bit, so the default MIP is exact).
float exact(float v) {
  return uintBitsToFloat(floatBitsToUint(v) ^ u_zero);
}

int oldest_layer() {
  return (u_head - u_size.z + u_capacity) % u_capacity;
}

struct Sample {
  float lum;
  vec3 rgb;
};

// The trilinear sample at p (voxel coordinates, t in time order).
Sample sample_at(vec3 p, int oldest) {
  vec3 last = vec3(u_size - 1);
  vec3 c = min(max(p, vec3(0.0)), last);
  ivec3 a = ivec3(c);  // truncation of a non-negative value: floor
  ivec3 b = min(a + 1, u_size - 1);
  vec3 f = c - vec3(a);
  int la = oldest + a.z;
  la -= la >= u_capacity ? u_capacity : 0;
  int lb = oldest + b.z;
  lb -= lb >= u_capacity ? u_capacity : 0;
  vec4 n00 = vec4(texelFetch(u_volume, ivec3(a.x, a.y, la), 0));
  vec4 n01 = vec4(texelFetch(u_volume, ivec3(b.x, a.y, la), 0));
  vec4 n10 = vec4(texelFetch(u_volume, ivec3(a.x, b.y, la), 0));
  vec4 n11 = vec4(texelFetch(u_volume, ivec3(b.x, b.y, la), 0));
  vec4 f00 = vec4(texelFetch(u_volume, ivec3(a.x, a.y, lb), 0));
  vec4 f01 = vec4(texelFetch(u_volume, ivec3(b.x, a.y, lb), 0));
  vec4 f10 = vec4(texelFetch(u_volume, ivec3(a.x, b.y, lb), 0));
  vec4 f11 = vec4(texelFetch(u_volume, ivec3(b.x, b.y, lb), 0));
  vec4 top0 = n00 + (n01 - n00) * f.x;
  vec4 bottom0 = n10 + (n11 - n10) * f.x;
  vec4 top1 = f00 + (f01 - f00) * f.x;
  vec4 bottom1 = f10 + (f11 - f10) * f.x;
  vec4 plane0 = top0 + (bottom0 - top0) * f.y;
  vec4 plane1 = top1 + (bottom1 - top1) * f.y;
  vec4 v = plane0 + (plane1 - plane0) * f.z;
  Sample s;
  if (u_rgb) {
    s.rgb = v.rgb;
    s.lum = exact(exact(exact(0.299 * v.r) + exact(0.587 * v.g)) + exact(0.114 * v.b));
  } else {
    s.lum = v.r;
    s.rgb = vec3(v.r);
  }
  return s;
}

bool passes(float lum) {
  return lum >= u_low && lum <= u_high;
}

// The CPU's to_byte(): round half away from zero (values are >= 0 here),
// clamped to 0..255; k / 255 is exactly k in the RGBA8 framebuffer.
vec3 to_colour(vec3 value) {
  return clamp(floor(value + 0.5), 0.0, 255.0) / 255.0;
}

void main() {
  vec2 position = gl_FragCoord.xy;  // (i + 0.5, j + 0.5); framebuffer row j is output row j
  o_colour = vec4(u_background / 255.0, 1.0);
  vec3 point = u_centre + ((position.x - 0.5 * u_view.x) * u_spacing) * u_right +
               ((position.y - 0.5 * u_view.y) * u_spacing) * u_down;
  vec3 o = u_perspective ? u_eye : point;
  vec3 d = u_perspective ? normalize(point - u_eye) : u_forward;

  // The box [-0.5, dim - 0.5], axis by axis.
  vec3 lo = vec3(-0.5);
  vec3 hi = vec3(u_size) - 0.5;
  float s_in = -3.0e38;
  float s_out = 3.0e38;
  for (int a = 0; a < 3; ++a) {
    if (d[a] == 0.0) {
      if (o[a] < lo[a] || o[a] > hi[a]) return;
      continue;
    }
    float t1 = (lo[a] - o[a]) / d[a];
    float t2 = (hi[a] - o[a]) / d[a];
    s_in = max(s_in, min(t1, t2));
    s_out = min(s_out, max(t1, t2));
  }
  if (!(s_in <= s_out)) return;
  float anchor = dot(-o, d);
  int k0 = int(ceil((s_in - anchor) / u_step));
  int k1 = int(floor((s_out - anchor) / u_step));
  if (k0 > k1) return;
  vec3 base = o + anchor * d;
  vec3 delta = u_step * d;
  int oldest = oldest_layer();

  if (u_mode == 0) {  // composite
    vec3 acc = vec3(0.0);
    float acc_a = 0.0;
    bool own = u_rgb && u_color;
    for (int k = k0; k <= k1; ++k) {
      Sample v = sample_at(base + float(k) * delta, oldest);
      if (!passes(v.lum)) continue;
      vec4 entry = texelFetch(u_table, ivec2(clamp(int(roundEven(v.lum)), 0, 255), 0), 0);
      if (entry.a <= 0.0) continue;
      float weight = (1.0 - acc_a) * entry.a;
      acc += weight * (own ? v.rgb : entry.rgb);
      acc_a += weight;
      if (!(acc_a < kOpaque)) break;
    }
    o_colour = vec4(to_colour(acc + (1.0 - acc_a) * u_background), 1.0);
    return;
  }

  if (u_mode == 1 || u_mode == 2) {  // MIP, MinIP
    bool is_max = u_mode == 1;
    bool per_channel = u_rgb && u_color;
    float start = is_max ? -1.0 : 256.0;
    vec3 best = vec3(start);
    float best_lum = start;
    bool found = false;
    for (int k = k0; k <= k1; ++k) {
      Sample v = sample_at(base + float(k) * delta, oldest);
      if (!passes(v.lum)) continue;
      found = true;
      if (per_channel) {
        best = is_max ? max(best, v.rgb) : min(best, v.rgb);
      } else {
        best_lum = is_max ? max(best_lum, v.lum) : min(best_lum, v.lum);
      }
    }
    if (found) o_colour = vec4(to_colour(per_channel ? best : vec3(best_lum)), 1.0);
    return;
  }

  // Iso: the first hit, refined between the sample before it and it.
  int hit = k1 + 1;
  for (int k = k0; k <= k1; ++k) {
    float lum = sample_at(base + float(k) * delta, oldest).lum;
    if (lum >= u_iso_hit && passes(lum)) {
      hit = k;
      break;
    }
  }
  if (hit > k1) return;
  float s = anchor + float(hit) * u_step;
  float now = sample_at(o + s * d, oldest).lum;
  if (hit > k0) {
    float before = sample_at(o + (anchor + float(hit - 1) * u_step) * d, oldest).lum;
    if (before < u_iso_hit && now > before) s -= u_step * (1.0 - (u_iso - before) / (now - before));
  }
  vec3 p = o + s * d;
  vec3 gradient = vec3(sample_at(p + vec3(1.0, 0.0, 0.0), oldest).lum - sample_at(p - vec3(1.0, 0.0, 0.0), oldest).lum,
                       sample_at(p + vec3(0.0, 1.0, 0.0), oldest).lum - sample_at(p - vec3(0.0, 1.0, 0.0), oldest).lum,
                       sample_at(p + vec3(0.0, 0.0, 1.0), oldest).lum - sample_at(p - vec3(0.0, 0.0, 1.0), oldest).lum);
  float len = length(gradient);
  vec3 normal = len > 0.0 ? -gradient / len : -d;
  float ndl = abs(dot(normal, -d));  // headlight: light and half vector along the view
  float n2 = ndl * ndl;  // ndl^32 by squaring (pow(0, y) is exp2(y * log2(0)) on some GPUs)
  float n8 = (n2 * n2) * (n2 * n2);
  float n32 = (n8 * n8) * (n8 * n8);
  float shade = 0.12 + 0.68 * ndl + 0.2 * n32;
  vec3 colour = u_rgb && u_color ? sample_at(p, oldest).rgb : vec3(255.0);
  o_colour = vec4(to_colour(min(vec3(255.0), colour * shade)), 1.0);
}
