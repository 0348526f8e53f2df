// Kernels written once with Google Highway (libhwy) and compiled for every
// SIMD target of the architecture, the best this CPU runs picked at run time
// (x86: SSE4, AVX2, AVX-512; arm: NEON, SVE; anything else: scalar). Each
// gives exactly the bytes of its scalar twin in kernels_fixed.h on every
// target (tests/resampler_test.cpp checks each target this CPU runs).
//
// Included by resampler.cpp and colour.cpp only.
#pragma once

#include <cstdint>

#include "sampling/kernels_fixed.h"

namespace stfx::kernels {

// linear_run_grey (kernels_fixed.h), a vector of pixels at a time.
void linear_run_grey_simd(const RowGeometry& g, const FixedWalk& w, int first, int last, std::uint8_t* row);
// cubic_run_grey (kernels_fixed.h), a vector of pixels at a time.
void cubic_run_grey_simd(const RowGeometry& g, const FixedWalk& w, int first, int last, std::uint8_t* row);

// Y, U and V bytes of n pixels from planar R, G, B: for each of the three
// outputs, coefficients holds {bias, cr, cg, cb} in 16-bit fixed point
// (bias including the rounding half), and out = (bias + cr*r + cg*g + cb*b)
// >> 16, which must lie in 0..255.
void yuv_of_planar(const std::int32_t* r, const std::int32_t* g, const std::int32_t* b, int n,
                   const std::int32_t* coefficients, std::uint8_t* y, std::uint8_t* u, std::uint8_t* v);

}  // namespace stfx::kernels
