// Heightfield expressions in u and v (muParser, Debian's libmuparser: a
// small, safe expression language: numbers, + - * / ^, comparisons, ?:, and
// functions such as sin, cos, tan, asin, acos, atan, sinh, cosh, tanh, exp,
// ln, log10, sqrt, abs, sign, rint, min, max; constants pi and _e). Nothing
// in it reaches files, memory or the process.
#pragma once

#include <memory>
#include <string>

#include "core/result.h"
#include "geometry/surface.h"

namespace stfx {

struct ExpressionError {
  int position = 0;  // 0-based character in the text
  std::string problem;
};

// The compiled expression, or where and why it is wrong. The result is
// thread-safe (a lock: evaluate it in bulk, once per surface change).
Result<std::shared_ptr<const ScalarField>> compile_expression(const std::string& text, ExpressionError& error);

}  // namespace stfx
