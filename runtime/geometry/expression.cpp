#include "geometry/expression.h"

#include <algorithm>
#include <cmath>
#include <mutex>

#include <muParser.h>

namespace stfx {

namespace {

constexpr std::size_t kMaxExpression = 4096;

class ExpressionField final : public ScalarField {
 public:
  explicit ExpressionField(const std::string& text) {
    parser_.DefineVar("u", &u_);
    parser_.DefineVar("v", &v_);
    parser_.DefineConst("pi", M_PI);
    parser_.SetExpr(text);
  }
  [[nodiscard]] double at(double u, double v) const override {
    const std::lock_guard lock(mutex_);
    u_ = u;
    v_ = v;
    try {
      return parser_.Eval();
    } catch (const mu::Parser::exception_type&) {
      return std::nan("");  // no point here: the pixel is background
    }
  }
  // Evaluates once, to report what only evaluation finds.
  void check() const {
    u_ = 0.5;
    v_ = 0.5;
    (void)parser_.Eval();
  }

 private:
  mutable std::mutex mutex_;
  mutable mu::Parser parser_;
  mutable double u_ = 0.0;
  mutable double v_ = 0.0;
};

}  // namespace

Result<std::shared_ptr<const ScalarField>> compile_expression(const std::string& text, ExpressionError& error) {
  if (text.size() > kMaxExpression) {
    error = {0, "longer than " + std::to_string(kMaxExpression) + " characters"};
    return bad_input(error.problem);
  }
  try {
    auto field = std::make_shared<ExpressionField>(text);
    field->check();
    return std::shared_ptr<const ScalarField>(std::move(field));
  } catch (const mu::Parser::exception_type& e) {
    error.position = std::max(0, static_cast<int>(e.GetPos()));
    error.problem = e.GetMsg();
    return bad_input(error.problem);
  } catch (const std::exception& e) {
    error = {0, e.what()};
    return bad_input(error.problem);
  }
}

}  // namespace stfx
