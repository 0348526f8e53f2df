// The CPU resampler: samples a VolumeView on a Plane into an output image.
//
// Semantics (the contract of docs/formats.md, matching vtkImageReslice with
// ResliceAxes columns (u, v, n, origin + u/2 + v/2), unit output spacing and
// Border on): a sample point inside [-0.5, dim-0.5] on every axis (with VTK's
// tolerance of 2^-17 voxel) is interpolated with its neighbourhood clamped at
// the edges; a point outside gets the background value. Results are rounded
// to nearest (floor(x + 0.5)) and clamped to 0..255.
//
// Each output pixel is computed independently, from its own coordinates, so
// the output does not depend on the thread count.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/enum_names.h"
#include "core/result.h"
#include "geometry/plane.h"
#include "stv/frame.h"
#include "stv/volume.h"

namespace stfx {

enum class Interpolation { Nearest, Linear, Cubic };  // cubic: Catmull-Rom (Keys a = -0.5), as VTK's
inline constexpr std::array<EnumName<Interpolation>, 3> kInterpolations{
    {{Interpolation::Nearest, "nearest"}, {Interpolation::Linear, "linear"}, {Interpolation::Cubic, "cubic"}}};

// --interp's value (BadInput naming the choices).
Result<Interpolation> parse_interpolation(const std::string& name);

struct SampleSettings {
  Interpolation interpolation = Interpolation::Linear;
  std::array<std::uint8_t, 4> background{0, 0, 0, 0};  // per channel
  int threads = 1;
};

// How the resampler splits one output row, for a device that must follow it
// bit for bit (the GLES shader): pixels [first, last] are inside the volume
// (the rest is background), the fixed-point kernels take [a, b] (empty when
// a > b), the pixels of [first, last] outside [a, b] are computed in double.
// `start` is the row's first sample point, `step` the x step of the plane.
struct RowSpan {
  int first = 0;
  int last = -1;
  int a = 0;
  int b = -1;
};
RowSpan row_span(int w, int h, int d, int channels, Interpolation interpolation, const glm::dvec3& start,
                 const glm::dvec3& step, int width);

// The voxel order this machine's kernels sample fastest with `interpolation`
// on volumes of `channels`: Strips for grey linear and cubic; Strips for the
// hand-written AVX2 cubic (3 or 4 channels); NarrowStrips for the portable
// kernels and the AVX-512 linear one everywhere else. Every order gives
// bit-identical output.
VoxelOrder fastest_voxel_order(Interpolation interpolation, int channels = 3);
// The same for sampling `planes` (all of a render's): Rows where every
// plane's pixel rows step one voxel along x and nowhere else (x-t
// cross-sections, frames, planes tilted only in y-t), whose rows the kernels
// copy or blend as whole runs of bytes, one page a row instead of one a
// strip (bench BM_ComparedOrder, x-t cross-section, grey: nearest 0.026 ms
// against 0.145 in narrow strips, linear 0.22 against 0.47 in strips, cubic
// 1.2 against 2.9); Rows too where every plane's rows step less than a
// kernel's threshold in t per pixel (grey linear 0.025 frames, grey cubic
// 0.008, the hand-written RGB cubic 0.05: planes nearly perpendicular to t,
// whose rows stay in one frame for long runs; slow plane, grey linear: 0.76
// ms against 1.03 in strips); else fastest_voxel_order(interpolation,
// channels).
VoxelOrder fastest_voxel_order(Interpolation interpolation, int channels, std::span<const Plane> planes);

// Which kernels resample, process-wide, so that tests and benchmarks can
// compare them: the best this CPU runs (the default: hand-written x86 ones
// where they measured faster), at most the AVX2 ones, or the portable
// (Highway) ones only. Nearest and linear give the same bytes on all three;
// cubic within one (the hand-written kernels fuse multiply-adds).
enum class KernelLimit { Best, Avx2, Portable };
void limit_kernels(KernelLimit limit);
// The limit named as the STFX_KERNELS environment variable gives it to the
// CLI and the benchmarks: "portable" (the portable kernels alone, what an arm
// CPU runs), "avx2" (every kernel, hand-written and portable, held to AVX2),
// "" (none). False, changing nothing, for any other name.
bool limit_kernels_by_name(std::string_view name);
bool avx512_kernels_run();  // whether this CPU has the AVX-512 kernel

// The portable (Highway) kernels: the SIMD targets they were built for that
// this CPU runs, best first ("AVX3", "AVX2", "SSE4", "SSSE3", "SCALAR" on
// x86; "SVE", "NEON" on arm), and the one they run with now. Tests and
// benchmarks may pin one ("" goes back to the best); every target gives the
// same bytes.
std::vector<std::string> portable_kernel_targets();
std::string portable_kernel_target();
void use_portable_kernel_target(const std::string& target);

// `out` must be allocated with out.layout.channels == volume.channels.
// The volume may be in either voxel order. No allocation: safe on the
// per-frame path.
void resample(const VolumeView& volume, const Plane& plane, Image& out, const SampleSettings& settings);

}  // namespace stfx
