// muParser evaluates z = f(x, y). It has no symbolic derivative, so the gradient is a central
// difference; muParser's own Parser::Diff is a 5-point stencil but scalar (4 Eval() calls per
// derivative) with a step of 1e-7 * x, or 1e-10 at x = 0, which loses ~6 digits there.
//
// Step: h = cbrt(eps) * max(|x|, |x1 - x0|) (Numerical Recipes 5.7: the range width is the
// "typical scale" of x). The error of (f(x+h) - f(x-h)) / (2h) is the truncation h^2 |f'''| / 6
// plus rounding ~ eps |f| / h, both ~ eps^(2/3) ~ 4e-11 relative for a function varying on the
// scale of the range, far below the float precision (6e-8) of the normals we output. The
// denominator is (x+h) - (x-h) as actually rounded, so the rounding of x +- h costs nothing.
// Limitation: a singularity within h of a grid point (but not on it) gives a finite, wrong slope.
//
// All samples go through muParser's bulk mode (arrays for x and y, one Eval call per chunk), which
// Debian's build runs on all cores with OpenMP.
#include "core/function_surface.h"

#include <muParser.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <vector>

#include "core/error.h"
#include "core/primitives.h"

namespace lightcast {
namespace {

constexpr const char* kField = "primitive/z";

std::string format_error(const mu::Parser::exception_type& e) {
  std::string message = e.GetMsg();
  while (!message.empty() && (message.back() == '.' || message.back() == ' ')) message.pop_back();
  if (e.GetCode() == mu::ecUNASSIGNABLE_TOKEN) message += " (the only variables are x and y)";
  // Some muParser messages ("Missing parenthesis", "Expression is empty") carry no position.
  if (message.find("position") == std::string::npos)
    message += " at position " + std::to_string(std::max(e.GetPos(), 0));
  return message;
}

// A lone '=' is muParser's assignment operator: it would overwrite x or y (in bulk mode the first
// element of the shared input array, from several threads at once).
std::optional<size_t> assignment_position(const std::string& s) {
  for (size_t i = 0; i < s.size(); ++i) {
    if (s[i] != '=') continue;
    const bool part_of_comparison =
        (i > 0 && std::string_view("=!<>").find(s[i - 1]) != std::string_view::npos) ||
        (i + 1 < s.size() && s[i + 1] == '=');
    if (!part_of_comparison) return i;
  }
  return std::nullopt;
}

// A parser for `expression` with x and y bound to the given storage (one double each, or arrays
// for bulk mode). Returns the error message instead when the expression is not a function of x, y.
std::optional<std::string> compile(mu::Parser& parser, const std::string& expression, double* x,
                                   double* y) {
  try {
    parser.DefineVar("x", x);
    parser.DefineVar("y", y);
    parser.SetExpr(expression);
    parser.Eval();  // muParser parses lazily: syntax errors surface on the first evaluation
    if (parser.GetNumResults() != 1)
      return "expected one value, got " + std::to_string(parser.GetNumResults()) +
             " (comma-separated expressions are not allowed)";
  } catch (const mu::Parser::exception_type& e) {
    return format_error(e);
  }
  // Checked after parsing so that a syntax error is reported as muParser found it.
  if (auto pos = assignment_position(expression))
    return "assignment \"=\" is not allowed at position " + std::to_string(*pos) +
           " (use \"==\" to compare)";
  return std::nullopt;
}

std::string at(double x, double y) {
  char buffer[96];
  std::snprintf(buffer, sizeof buffer, "x=%.9g, y=%.9g", x, y);
  return buffer;
}

// Grid coordinates along one axis, with the central-difference neighbours of each.
struct Axis {
  std::vector<double> value, plus, minus;
  Axis(double lo, double hi, int cells) {
    const double scale = std::abs(hi - lo);
    for (int i = 0; i <= cells; ++i) {
      // Interpolated, not accumulated, so that the last sample is exactly `hi`.
      const double v = i == cells ? hi : lo + (hi - lo) * (double(i) / cells);
      double h = std::cbrt(DBL_EPSILON) * std::max(std::abs(v), scale);
      if (h == 0.0) h = std::cbrt(DBL_EPSILON);
      value.push_back(v);
      plus.push_back(v + h);
      minus.push_back(v - h);
    }
  }
};

// normalize(a, b, 1) without overflow for huge slopes.
void write_normal(double a, double b, float* out) {
  const double m = std::max({std::abs(a), std::abs(b), 1.0});
  const double x = a / m, y = b / m, z = 1.0 / m;
  const double len = std::sqrt(x * x + y * y + z * z);
  out[0] = float(x / len);
  out[1] = float(y / len);
  out[2] = float(z / len);
}

}  // namespace

std::optional<std::string> function_expression_error(const std::string& expression) {
  mu::Parser parser;
  double x = 0.0, y = 0.0;
  return compile(parser, expression, &x, &y);
}

void sample_function_surface(const FunctionSurface& s, float* positions, float* normals) {
  const int nx = s.resolution.x, ny = s.resolution.y;
  const Axis ax(s.x_range[0], s.x_range[1], nx), ay(s.y_range[0], s.y_range[1], ny);
  const size_t columns = size_t(nx) + 1, points = columns * (size_t(ny) + 1);

  // Five samples per grid point: f(x,y), f(x+h,y), f(x-h,y), f(x,y+h), f(x,y-h).
  constexpr size_t kStencil = 5;
  constexpr size_t kChunk = 8192;  // grid points per bulk call: ~1 ms of work, 1 MB of buffers
  std::vector<double> in_x(kStencil * kChunk), in_y(kStencil * kChunk), out(kStencil * kChunk);
  mu::Parser parser;
  if (auto error = compile(parser, s.z, in_x.data(), in_y.data())) throw SceneError(*error, kField);

  for (size_t first = 0; first < points; first += kChunk) {
    const size_t n = std::min(kChunk, points - first);
    for (size_t k = 0; k < n; ++k) {
      const size_t i = (first + k) % columns, j = (first + k) / columns;
      const double x = ax.value[i], y = ay.value[j];
      double* px = &in_x[kStencil * k];
      double* py = &in_y[kStencil * k];
      px[0] = x, py[0] = y;
      px[1] = ax.plus[i], py[1] = y;
      px[2] = ax.minus[i], py[2] = y;
      px[3] = x, py[3] = ay.plus[j];
      px[4] = x, py[4] = ay.minus[j];
    }
    try {
      parser.Eval(out.data(), int(kStencil * n));
    } catch (const mu::Parser::exception_type& e) {
      throw SceneError(format_error(e), kField);
    }
    for (size_t k = 0; k < n; ++k) {
      const size_t v = first + k, i = v % columns, j = v / columns;
      const double* f = &out[kStencil * k];
      const float z = float(f[0]);
      if (!std::isfinite(f[0]) || !std::isfinite(z))
        throw SceneError("function z is not finite at " + at(ax.value[i], ay.value[j]), kField);
      const double dfdx = (f[1] - f[2]) / (ax.plus[i] - ax.minus[i]);
      const double dfdy = (f[3] - f[4]) / (ay.plus[j] - ay.minus[j]);
      if (!std::isfinite(dfdx) || !std::isfinite(dfdy))
        throw SceneError(
            "the gradient of function z is not finite at " + at(ax.value[i], ay.value[j]), kField);
      positions[3 * v + 0] = float(ax.value[i]);
      positions[3 * v + 1] = float(ay.value[j]);
      positions[3 * v + 2] = z;
      write_normal(-dfdx, -dfdy, &normals[3 * v]);
    }
  }
}

}  // namespace lightcast
