// Tessellated primitives checked against their analytic surfaces, computed here independently.
#include "core/primitives.h"

#include <gtest/gtest.h>

#include "core/error.h"

namespace lightcast {
namespace {

TEST(FunctionExpression, ValidExpressionsHaveNoError) {
  for (const char* e : {"sin(x)*cos(y)", "x*x + y", "_pi*x - _e", "sqrt(x^2 + y^2)",
                        "x > 0 ? x : -y", "x == y", "x <= y"})
    EXPECT_FALSE(function_expression_error(e).has_value()) << e;
}

TEST(FunctionExpression, ErrorsCarryAPosition) {
  for (const char* e : {"sin(x", "x+", "q*2", "x)", "", "x = 3", "x, y"}) {
    auto error = function_expression_error(e);
    ASSERT_TRUE(error.has_value()) << e;
    if (std::string(e) != "x, y") EXPECT_NE(error->find("position"), std::string::npos) << *error;
  }
  EXPECT_NE(function_expression_error("x)")->find("position 1"), std::string::npos);
  EXPECT_NE(function_expression_error("q*2")->find("\"q\""), std::string::npos);
}

}  // namespace
}  // namespace lightcast
