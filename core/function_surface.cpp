// muParser evaluates z = f(x, y). It has no symbolic derivative, so the gradient is a central
// difference. muParser's own Parser::Diff (a 5-point stencil, 4 Eval() calls per derivative) takes
// a step of 1e-7 * x, or 1e-10 at x = 0: measured, its error is ~1e-6 near x = 0 (cancellation
// against f's own value), against ~2e-10 for the step below.
//
// Step: h = cbrt(eps) * max(|x|, |x1 - x0|) (Numerical Recipes 5.7: the range width is the
// "typical scale" of x). The error of (f(x+h) - f(x-h)) / (2h) is the truncation h^2 |f'''| / 6
// plus rounding ~ eps |f| / h: for sin(x) on [-3, 3], h = 3.6e-5, 2e-10 + 1e-11 (measured 2e-10),
// far below the float precision (6e-8) of the normals we output. The
// denominator is (x+h) - (x-h) as actually rounded, so the rounding of x +- h costs nothing.
// Limitation: a singularity within h of a grid point (but not on it) gives a finite, wrong slope.
//
// Evaluation is muParser's scalar Eval(), rows spread over TBB's threads, a parser per thread.
// Its bulk mode (Eval(results, n) over arrays of x and y) was not faster when measured with
// bench/primitives_bench's BM_FunctionSurface, and Debian builds it with OpenMP, which would
// start a second thread pool beside TBB's.
#include "core/function_surface.h"

#include <muParser.h>
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <vector>

#include "core/cancellation.h"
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

// A lone '=' is muParser's assignment operator: "x = 3" would overwrite the variable the sampler
// sets, and make z a constant rather than a function.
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

// A parser for `expression` with x and y bound to the given storage. Returns the error message
// instead when the expression is not a single function of x and y.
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
    CancelPoll poll;
    for (int i = 0; i <= cells; ++i) {
      poll.tick();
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

namespace {

// One thread's parser, bound to its own x and y.
class Sampler {
 public:
  explicit Sampler(const std::string& expression) {
    if (auto error = compile(parser_, expression, &x_, &y_)) throw SceneError(*error, kField);
  }
  // The parser holds pointers to x_ and y_: a copy would read the original's.
  Sampler(const Sampler&) = delete;
  Sampler& operator=(const Sampler&) = delete;

  enum class Result { ok, value_not_finite, gradient_not_finite };

  // f at grid point (i, j), and its gradient by central differences.
  Result sample(const Axis& ax, const Axis& ay, size_t i, size_t j, float* position,
                float* normal) {
    const double x = ax.value[i], y = ay.value[j];
    const double f = eval(x, y);
    const auto z = float(f);
    if (!std::isfinite(f) || !std::isfinite(z)) return Result::value_not_finite;
    const double dfdx = (eval(ax.plus[i], y) - eval(ax.minus[i], y)) / (ax.plus[i] - ax.minus[i]);
    const double dfdy = (eval(x, ay.plus[j]) - eval(x, ay.minus[j])) / (ay.plus[j] - ay.minus[j]);
    if (!std::isfinite(dfdx) || !std::isfinite(dfdy)) return Result::gradient_not_finite;
    position[0] = float(x);
    position[1] = float(y);
    position[2] = z;
    write_normal(-dfdx, -dfdy, normal);
    return Result::ok;
  }

 private:
  double eval(double x, double y) {
    x_ = x, y_ = y;
    try {
      return parser_.Eval();
    } catch (const mu::Parser::exception_type& e) {
      throw SceneError(format_error(e), kField);
    }
  }

  mu::Parser parser_;
  double x_ = 0.0, y_ = 0.0;
};

}  // namespace

void sample_function_surface(const FunctionSurface& s, float* positions, float* normals) {
  const int nx = s.resolution.x, ny = s.resolution.y;
  // A bad expression is reported here, once, rather than by every task.
  if (auto error = function_expression_error(s.z)) throw SceneError(*error, kField);
  const Axis ax(s.x_range[0], s.x_range[1], nx), ay(s.y_range[0], s.y_range[1], ny);
  const size_t columns = size_t(nx) + 1, rows = size_t(ny) + 1;

  // The first failing vertex in row-major order, whatever order the tasks run in, so that the
  // error names the same point every time.
  constexpr size_t kNone = std::numeric_limits<size_t>::max();
  std::atomic<size_t> first_failure{kNone};
  const size_t grain = std::max<size_t>(1, 4096 / columns);  // rows per task: >= ~4096 points
  // A parser per thread (compiling one costs ~40 us, a task ~1 ms).
  tbb::enumerable_thread_specific<std::unique_ptr<Sampler>> samplers;
  // A task's rows can be long (a row of a 20M x 1 grid is all of it): the tasks poll for
  // cancellation themselves, counting a sample (5 evaluations) as one step per character of
  // the expression, a bound on its tokens and so on the cost of an evaluation (a long
  // expression is polled for more often).
  const uint64_t sample_steps = 5 * std::max<uint64_t>(1, s.z.size());
  // simple_partitioner: small tasks that an idle thread can steal when a worker is preempted (the
  // auto partitioner hands out a few large ones; on a busy machine the caller then waits).
  tbb::parallel_for(
      tbb::blocked_range<size_t>(0, rows, grain),
      [&](const auto& range) {
        if (range.begin() * columns > first_failure.load(std::memory_order_relaxed)) return;
        auto& local = samplers.local();
        if (!local) local = std::make_unique<Sampler>(s.z);
        Sampler& sampler = *local;
        CancelPoll poll;
        for (size_t j = range.begin(); j != range.end(); ++j)
          for (size_t i = 0; i < columns; ++i) {
            poll.tick(sample_steps);
            const size_t v = j * columns + i;
            const auto result = sampler.sample(ax, ay, i, j, &positions[3 * v], &normals[3 * v]);
            if (result == Sampler::Result::ok) continue;
            // Keep the smallest index (std::atomic has no fetch_min before C++26).
            size_t seen = first_failure.load();
            while (v < seen && !first_failure.compare_exchange_weak(seen, v)) {
            }
            return;
          }
      },
      tbb::simple_partitioner());
  throw_if_cancelled();  // unsampled rows would otherwise pass as a surface
  if (const size_t v = first_failure.load(); v != kNone) {
    const size_t i = v % columns, j = v / columns;
    float position[3], normal[3];
    const bool value_bad =
        Sampler(s.z).sample(ax, ay, i, j, position, normal) == Sampler::Result::value_not_finite;
    throw SceneError(std::string(value_bad ? "function z is not finite at "
                                           : "the gradient of function z is not finite at ") +
                         at(ax.value[i], ay.value[j]),
                     kField);
  }
}

}  // namespace lightcast
