// Front-to-back compositing of the classified, run-length encoded slices
// into the base plane (Lacroute & Levoy 1994, section 4): one base-plane row
// at a time (rows spread over threads), slice by slice. Per slice the row
// reads two voxel lines; only the pixels under a run of non-transparent
// voxels of either line are visited, and pixels that became opaque (alpha >=
// 0.99, the ray caster's early termination) are linked past, so that each
// visit jumps over both transparent voxels and opaque pixels. The voxels a
// pixel run needs are decoded once per line into premultiplied colour and
// opacity (corrected for the slice distance; crop box, cut plane and
// shading applied per voxel), then every pixel blends two or four of them
// with the slice's constant weights (per-pixel weights in perspective).
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include <glm/geometric.hpp>

#include "volumepro/shear_warp.h"

namespace stfx::volumepro {

namespace {

using V4 = float __attribute__((vector_size(16)));
constexpr float kOpaque = 0.99f;

// {r, g, b, 1} of a voxel as floats (SSE2: four bytes widened at once).
[[gnu::always_inline]] inline V4 colour_of(const Voxel& v) {
#if defined(__SSE2__)
  int bytes = 0;
  std::memcpy(&bytes, &v.r, 4);
  const __m128i zero = _mm_setzero_si128();
  const __m128i words = _mm_unpacklo_epi8(_mm_cvtsi32_si128(bytes), zero);
  return V4(_mm_cvtepi32_ps(_mm_unpacklo_epi16(words, zero))) + V4{0, 0, 0, 1};
#else
  return V4{static_cast<float>(v.r), static_cast<float>(v.g), static_cast<float>(v.b), 1};
#endif
}

struct Context {
  const BoardMemory& m;
  const Factor& f;
  std::vector<float> alpha;  // per 12-bit opacity, corrected for the slice distance
  std::vector<float> shade;  // per normal code (empty: no shading)
  bool clipping = false;
  bool crop = false;
  int lo[3] = {0, 0, 0};  // crop box in (a, b, c) order
  int hi[3] = {0, 0, 0};
  bool cut = false;
  CutPlane plane;
  double n[3] = {0, 0, 0};  // cut normal in (a, b, c) order, unit

  Context(const BoardMemory& memory, const Factor& factor, const RenderParams& p) : m(memory), f(factor) {
    alpha.resize(kOpacityOne + 1);
    for (int o = 0; o <= kOpacityOne; ++o) {
      alpha[static_cast<std::size_t>(o)] =
          static_cast<float>(1.0 - std::pow(1.0 - static_cast<double>(o) / kOpacityOne, f.path));
    }
    if (p.shading.enabled) {
      const glm::dvec3 view = glm::normalize(p.view.forward * m.spacing());
      shade.resize(kNormalCodes);
      for (int code = 0; code < kNormalCodes; ++code) {
        const double ndl =
            code == kNoNormal ? 1.0 : std::abs(glm::dot(decode_normal(static_cast<std::uint16_t>(code)), view));
        shade[static_cast<std::size_t>(code)] = static_cast<float>(
            p.shading.ambient + p.shading.diffuse * ndl + p.shading.specular * std::pow(ndl, p.shading.shininess));
      }
    }
    crop = p.crop.enabled;
    const int axes[3] = {f.a, f.b, f.c};
    for (int k = 0; k < 3; ++k) {
      lo[k] = p.crop.lo[static_cast<std::size_t>(axes[k])];
      hi[k] = p.crop.hi[static_cast<std::size_t>(axes[k])];
    }
    cut = p.cut.enabled;
    plane = p.cut;
    const glm::dvec3 unit = glm::normalize(p.cut.normal);
    for (int k = 0; k < 3; ++k) n[k] = unit[axes[k]];
    clipping = crop || cut;
  }

  // Whether line (row, slice) is cropped away entirely.
  [[nodiscard]] bool cropped(int row, int slice) const {
    return crop && (row < lo[1] || row > hi[1] || slice < lo[2] || slice > hi[2]);
  }

  // Voxels [a0, a0 + count) of a line into premultiplied colour + opacity.
  void convert(const Voxel* v, int a0, int count, int row, int slice, V4* out) const {
    if (!clipping && shade.empty()) {
      for (int k = 0; k < count; ++k) out[k] = alpha[v[k].opacity] * colour_of(v[k]);
      return;
    }
    const double base = n[1] * row + n[2] * slice;
    for (int k = 0; k < count; ++k) {
      const int position = a0 + k;
      float a = alpha[v[k].opacity];
      if (crop && (position < lo[0] || position > hi[0])) a = 0;
      if (cut) a *= static_cast<float>(cut_weight(plane, base + n[0] * position));
      const float c = shade.empty() ? a : a * shade[v[k].normal];
      V4 premultiplied = c * colour_of(v[k]);
      premultiplied[3] = a;
      out[k] = premultiplied;
    }
  }
};

// Reads voxels of one line in increasing order (the cursor only advances).
class LineReader {
 public:
  LineReader(LineRef line, int n, int row, int slice) : line_(line), n_(n), row_(row), slice_(slice) {}

  [[nodiscard]] const LineRef& line() const { return line_; }

  // Voxels lo..hi (indices clamped to the line, lo >= -1, hi <= n) into out[0..hi-lo].
  void read(const Context& x, int lo, int hi, V4* out) {
    const int clo = std::clamp(lo, 0, n_ - 1);
    const int chi = std::clamp(hi, 0, n_ - 1);
    V4* o = out + (clo - lo);
    while (cursor_ < line_.count && line_.spans[cursor_].start + line_.spans[cursor_].length <= clo) ++cursor_;
    int position = clo;
    for (int s = cursor_; s < line_.count && line_.spans[s].start <= chi; ++s) {
      const Span& span = line_.spans[s];
      const int from = std::max(clo, static_cast<int>(span.start));
      const int to = std::min(chi, span.start + span.length - 1);
      for (; position < from; ++position) o[position - clo] = V4{0, 0, 0, 0};
      x.convert(line_.voxels + span.voxel + (from - span.start), from, to - from + 1, row_, slice_, o + (from - clo));
      position = to + 1;
    }
    for (; position <= chi; ++position) o[position - clo] = V4{0, 0, 0, 0};
    if (lo < clo) out[0] = o[0];
    if (hi > chi) out[hi - lo] = o[chi - clo];
  }

 private:
  LineRef line_;
  int n_;
  int row_;
  int slice_;
  int cursor_ = 0;
};

struct Scratch {
  std::vector<V4> acc;
  std::vector<V4> t0;
  std::vector<V4> t1;
  std::vector<int> link;  // opaque pixels point past themselves
};

int find_open(int* link, int i) {
  while (link[i] != i) {
    link[i] = link[link[i]];
    i = link[i];
  }
  return i;
}

// Calls visit(s, e) for the union of the two lines' runs, as maximal voxel
// intervals [s, e), widened by one at either end of the line (the clamped
// neighbourhood reaches past it).
template <class Visit>
void union_runs(const LineRef& l0, const LineRef& l1, int n, Visit&& visit) {
  int k0 = 0;
  int k1 = 0;
  bool open = false;
  int s = 0;
  int e = 0;
  while (k0 < l0.count || k1 < l1.count) {
    const Span* span = nullptr;
    if (k1 >= l1.count || (k0 < l0.count && l0.spans[k0].start <= l1.spans[k1].start)) {
      span = &l0.spans[k0++];
    } else {
      span = &l1.spans[k1++];
    }
    int start = span->start;
    int end = span->start + span->length;
    if (start == 0) start = -1;
    if (end == n) end = n + 1;
    if (open && start <= e) {
      e = std::max(e, end);
      continue;
    }
    if (open) visit(s, e);
    open = true;
    s = start;
    e = end;
  }
  if (open) visit(s, e);
}

void composite_row(const Context& x, const SliceTable& table, int j, Scratch& scratch, float* out) {
  const Factor& f = x.f;
  const BoardMemory& m = x.m;
  const int width = f.width;
  V4* acc = scratch.acc.data();
  int* link = scratch.link.data();
  for (int i = 0; i < width; ++i) acc[i] = V4{0, 0, 0, 0};
  for (int i = 0; i <= width; ++i) link[i] = i;
  const auto& encoding = m.lines[static_cast<std::size_t>(f.layout)];
  SliceRow slice;
  for (int n = 0, k = f.k_first; n < f.nc; ++n, k += f.k_step) {
    if (!table.row(j, k, slice)) continue;
    const auto line_at = [&](int r) -> LineRef {
      if (x.cropped(r, k)) return {};
      const LineSlot where = line_slot(m, f, k, r);
      return encoding[static_cast<std::size_t>(where.slot)].line(where.line);
    };
    const float fy = slice.fy;
    const float fx = slice.fx;
    const int shift = slice.shift;
    const Columns& columns = slice.columns;
    LineReader read0(line_at(slice.r0), f.na, slice.r0, k);
    LineReader read1(fy > 0 ? line_at(slice.r1) : LineRef{}, f.na, slice.r1, k);
    if (read0.line().count == 0 && read1.line().count == 0) continue;
    const auto pixels_of = [&](int s, int e, int& p0, int& p1) {
      if (!f.perspective) {
        p0 = s - shift - (fx > 0 ? 1 : 0);
        p1 = e - 1 - shift;
      } else {
        p0 = floor_int((s - 1 - columns.offset) / columns.slope);
        p1 = floor_int((e - columns.offset) / columns.slope) + 1;
      }
      p0 = std::max(p0, slice.lo);
      p1 = std::min(p1, slice.hi);
    };
    const auto blend = [&](int p, int q) {
      int lo = 0, hi = 0;
      if (!f.perspective) {
        lo = p + shift;
        hi = q + shift + (fx > 0 ? 1 : 0);
      } else {
        int index = 0;
        float unused = 0;
        split(columns.at(p), index, unused);
        lo = std::max(index, -1);
        split(columns.at(q), index, unused);
        hi = std::min(index + 1, f.na);
      }
      V4* t0 = scratch.t0.data();
      V4* t1 = fy > 0 ? scratch.t1.data() : t0;
      read0.read(x, lo, hi, t0);
      if (fy > 0) read1.read(x, lo, hi, t1);
      const auto accumulate = [&](int i, V4 sample) {
        V4& a = acc[i];
        a += (1 - a[3]) * sample;
        if (a[3] >= kOpaque) link[i] = i + 1;
      };
      if (f.perspective) {
        const int last = hi - lo - 1;
        for (int i = p; i <= q; ++i) {
          int index = 0;
          float gx = 0;
          split(columns.at(i), index, gx);
          const int o = std::clamp(index - lo, 0, std::max(last, 0));
          const V4 top = t0[o] + fy * (t1[o] - t0[o]);
          const V4 bottom = t0[o + 1] + fy * (t1[o + 1] - t0[o + 1]);
          accumulate(i, top + gx * (bottom - top));
        }
      } else if (fx == 0 && fy == 0) {
        for (int i = p; i <= q; ++i) accumulate(i, t0[i - p]);
      } else if (fy == 0) {
        for (int i = p; i <= q; ++i) accumulate(i, t0[i - p] + fx * (t0[i - p + 1] - t0[i - p]));
      } else if (fx == 0) {
        for (int i = p; i <= q; ++i) accumulate(i, t0[i - p] + fy * (t1[i - p] - t0[i - p]));
      } else {
        // Down the two rows first, then across: each blended column serves two pixels.
        V4 left = t0[0] + fy * (t1[0] - t0[0]);
        for (int i = p; i <= q; ++i) {
          const int o = i - p + 1;
          const V4 right = t0[o] + fy * (t1[o] - t0[o]);
          accumulate(i, left + fx * (right - left));
          left = right;
        }
      }
    };
    union_runs(read0.line(), read1.line(), f.na, [&](int s, int e) {
      int p0 = 0, p1 = 0;
      pixels_of(s, e, p0, p1);
      for (int i = p0 <= p1 ? find_open(link, p0) : p1 + 1; i <= p1;) {
        int q = i;
        while (q < p1 && link[q + 1] == q + 1) ++q;
        blend(i, q);
        i = find_open(link, q + 1);
      }
    });
  }
  for (int i = 0; i < width; ++i) {
    for (int c = 0; c < 4; ++c) out[4 * static_cast<std::size_t>(i) + static_cast<std::size_t>(c)] = acc[i][c];
  }
}

}  // namespace

void composite_base_plane(const BoardMemory& m, const Factor& f, const RenderParams& params, int threads,
                          BasePlane& base) {
  const Context context(m, f, params);
  const SliceTable table(f);
  // Decoded voxels of one pixel run: up to the row's width (perspective: its
  // voxel span) plus the clamped neighbours.
  const std::size_t decoded = static_cast<std::size_t>(std::max(f.width, f.na)) + 4;
#pragma omp parallel num_threads(threads)
  {
    Scratch scratch;
    scratch.acc.resize(static_cast<std::size_t>(f.width));
    scratch.link.resize(static_cast<std::size_t>(f.width) + 1);
    scratch.t0.resize(decoded);
    scratch.t1.resize(decoded);
#pragma omp for schedule(dynamic, 4)
    for (int j = 0; j < f.height; ++j) {
      composite_row(context, table, j, scratch,
                    base.pixels.data() + static_cast<std::size_t>(j) * static_cast<std::size_t>(f.width) * 4);
    }
  }
}

}  // namespace stfx::volumepro
