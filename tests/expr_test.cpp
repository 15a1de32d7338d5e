#include "scene/expr.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "util/strings.h"

namespace raymarch::expr {
namespace {

const std::vector<std::string> kTime = {"t"};

double evalAt(std::string_view text, double t) {
  const double values[] = {t};
  return Expression::parse(text, kTime).eval(values);
}

double evalConst(std::string_view text) { return Expression::parse(text, {}).eval({}); }

void expectError(std::string_view text, int offset, const std::string& message,
                 const std::vector<std::string>& variables = kTime) {
  SCOPED_TRACE(std::string(text));
  try {
    Expression::parse(text, variables);
    ADD_FAILURE() << "expected ExprError '" << message << "'";
  } catch (const ExprError& e) {
    EXPECT_EQ(e.message, message);
    EXPECT_EQ(std::string(e.what()), message);
    EXPECT_EQ(e.offset, offset);
  }
}

TEST(Expr, Numbers) {
  EXPECT_DOUBLE_EQ(evalConst("1"), 1.0);
  EXPECT_DOUBLE_EQ(evalConst("1.5"), 1.5);
  EXPECT_DOUBLE_EQ(evalConst(".5"), 0.5);
  EXPECT_DOUBLE_EQ(evalConst("1."), 1.0);
  EXPECT_DOUBLE_EQ(evalConst("1e-3"), 0.001);
  EXPECT_DOUBLE_EQ(evalConst("2.5E+2"), 250.0);
  EXPECT_DOUBLE_EQ(evalConst(".25e1"), 2.5);
  EXPECT_DOUBLE_EQ(evalConst("  42\t"), 42.0);
}

TEST(Expr, Precedence) {
  EXPECT_DOUBLE_EQ(evalConst("1+2*3"), 7.0);
  EXPECT_DOUBLE_EQ(evalConst("(1+2)*3"), 9.0);
  EXPECT_DOUBLE_EQ(evalConst("10-4-3"), 3.0);
  EXPECT_DOUBLE_EQ(evalConst("12/3/2"), 2.0);
  EXPECT_DOUBLE_EQ(evalConst("2*3%4"), 2.0);
  EXPECT_DOUBLE_EQ(evalConst("7%3"), 1.0);
  EXPECT_DOUBLE_EQ(evalConst("-7%3"), -1.0);  // fmod keeps the sign of the dividend
  EXPECT_DOUBLE_EQ(evalConst("7.5%2"), 1.5);
  EXPECT_DOUBLE_EQ(evalConst("2^3^2"), 512.0);  // right-associative
  EXPECT_DOUBLE_EQ(evalConst("(2^3)^2"), 64.0);
  EXPECT_DOUBLE_EQ(evalConst("-2^2"), -4.0);
  EXPECT_DOUBLE_EQ(evalConst("(-2)^2"), 4.0);
  EXPECT_DOUBLE_EQ(evalConst("2^-1"), 0.5);
  EXPECT_DOUBLE_EQ(evalConst("2^-1^2"), 0.5);  // 2^(-(1^2))
  EXPECT_DOUBLE_EQ(evalConst("3*2^2"), 12.0);
  EXPECT_DOUBLE_EQ(evalConst("--2"), 2.0);
  EXPECT_DOUBLE_EQ(evalConst("+-+3"), -3.0);
  EXPECT_DOUBLE_EQ(evalConst("2*-3"), -6.0);
  EXPECT_DOUBLE_EQ(evalConst("1 - -1"), 2.0);
  EXPECT_DOUBLE_EQ(evalConst("-(1+2)*4"), -12.0);
  EXPECT_DOUBLE_EQ(evalConst("((((5))))"), 5.0);
  // Same results when nothing can be constant-folded.
  EXPECT_DOUBLE_EQ(evalAt("t+2*t", 1.0), 3.0);
  EXPECT_DOUBLE_EQ(evalAt("t^3^t", 2.0), 512.0);
  EXPECT_DOUBLE_EQ(evalAt("-t^2", 2.0), -4.0);
  EXPECT_DOUBLE_EQ(evalAt("t-t-t", 3.0), -3.0);
  EXPECT_DOUBLE_EQ(evalAt("t/t/2", 4.0), 0.5);
  EXPECT_DOUBLE_EQ(evalAt("-t%3", 7.0), -1.0);
  EXPECT_DOUBLE_EQ(evalAt("sin(t)/2+0.5", 0.5), std::sin(0.5) / 2 + 0.5);
}

TEST(Expr, Constants) {
  EXPECT_DOUBLE_EQ(evalConst("pi"), std::numbers::pi);
  EXPECT_DOUBLE_EQ(evalConst("tau"), 2 * std::numbers::pi);
  EXPECT_DOUBLE_EQ(evalConst("e"), std::numbers::e);
  EXPECT_DOUBLE_EQ(evalConst("2*pi"), 2 * std::numbers::pi);
  // A variable of the same name shadows the constant.
  const double values[] = {3.0};
  EXPECT_DOUBLE_EQ(Expression::parse("e*2", {"e"}).eval(values), 6.0);
}

struct Unary {
  const char* name;
  std::function<double(double)> reference;
};

TEST(Expr, UnaryFunctionsMatchCmath) {
  const Unary functions[] = {
      {"sin", [](double x) { return std::sin(x); }},
      {"cos", [](double x) { return std::cos(x); }},
      {"tan", [](double x) { return std::tan(x); }},
      {"asin", [](double x) { return std::asin(x); }},
      {"acos", [](double x) { return std::acos(x); }},
      {"atan", [](double x) { return std::atan(x); }},
      {"sinh", [](double x) { return std::sinh(x); }},
      {"cosh", [](double x) { return std::cosh(x); }},
      {"tanh", [](double x) { return std::tanh(x); }},
      {"exp", [](double x) { return std::exp(x); }},
      {"log", [](double x) { return std::log(x); }},
      {"log2", [](double x) { return std::log2(x); }},
      {"sqrt", [](double x) { return std::sqrt(x); }},
      {"abs", [](double x) { return std::fabs(x); }},
      {"sign", [](double x) { return x > 0 ? 1.0 : x < 0 ? -1.0 : 0.0; }},
      {"floor", [](double x) { return std::floor(x); }},
      {"ceil", [](double x) { return std::ceil(x); }},
      {"fract", [](double x) { return x - std::floor(x); }},
      {"round", [](double x) { return std::round(x); }},
      {"radians", [](double x) { return x * std::numbers::pi / 180.0; }},
      {"degrees", [](double x) { return x * 180.0 / std::numbers::pi; }},
  };
  const double inputs[] = {-2.5, -0.75, -0.5, 0.0, 0.3, 0.5, 0.99, 1.5, 2.5, 7.25};
  for (const Unary& f : functions) {
    const Expression viaVariable = Expression::parse(std::string(f.name) + "(t)", kTime);
    for (double x : inputs) {
      SCOPED_TRACE(std::string(f.name) + "(" + std::to_string(x) + ")");
      const double want = f.reference(x);
      const double got = viaVariable.eval(std::span<const double>(&x, 1));
      const double folded = evalConst(std::string(f.name) + "(" + std::to_string(x) + ")");
      if (std::isnan(want)) {
        EXPECT_TRUE(std::isnan(got));
        EXPECT_TRUE(std::isnan(folded));
      } else {
        EXPECT_DOUBLE_EQ(got, want);
        EXPECT_DOUBLE_EQ(folded, f.reference(std::stod(std::to_string(x))));
      }
    }
  }
}

TEST(Expr, SpecificFunctionValues) {
  EXPECT_DOUBLE_EQ(evalConst("sign(-3)"), -1.0);
  EXPECT_DOUBLE_EQ(evalConst("sign(0)"), 0.0);
  EXPECT_DOUBLE_EQ(evalConst("fract(-1.25)"), 0.75);
  EXPECT_DOUBLE_EQ(evalConst("round(2.5)"), 3.0);
  EXPECT_DOUBLE_EQ(evalConst("round(-2.5)"), -3.0);
  EXPECT_DOUBLE_EQ(evalConst("degrees(pi)"), 180.0);
  EXPECT_DOUBLE_EQ(evalConst("radians(90)"), std::numbers::pi / 2);
  EXPECT_DOUBLE_EQ(evalConst("mod(-1, 3)"), 2.0);   // GLSL mod, unlike %
  EXPECT_DOUBLE_EQ(evalConst("mod(5.5, 2)"), 1.5);
  EXPECT_DOUBLE_EQ(evalConst("mod(1, -3)"), -2.0);
  EXPECT_DOUBLE_EQ(evalConst("-1 % 3"), -1.0);
  EXPECT_DOUBLE_EQ(evalConst("clamp(5, 0, 1)"), 1.0);
  EXPECT_DOUBLE_EQ(evalConst("clamp(-5, 0, 1)"), 0.0);
  EXPECT_DOUBLE_EQ(evalConst("clamp(0.25, 0, 1)"), 0.25);
  EXPECT_DOUBLE_EQ(evalConst("mix(2, 4, 0.25)"), 2.5);
  EXPECT_DOUBLE_EQ(evalConst("step(1, 0.5)"), 0.0);
  EXPECT_DOUBLE_EQ(evalConst("step(1, 1)"), 1.0);
  EXPECT_DOUBLE_EQ(evalConst("smoothstep(0, 2, -1)"), 0.0);
  EXPECT_DOUBLE_EQ(evalConst("smoothstep(0, 2, 3)"), 1.0);
  EXPECT_DOUBLE_EQ(evalConst("smoothstep(0, 2, 1)"), 0.5);
  EXPECT_DOUBLE_EQ(evalConst("smoothstep(0, 4, 1)"), 0.15625);  // x=1/4: x*x*(3-2x)
  EXPECT_DOUBLE_EQ(evalConst("atan(1, -1)"), std::atan2(1.0, -1.0));
  EXPECT_DOUBLE_EQ(evalConst("min(2, max(3, 1))"), 2.0);
}

struct Binary {
  const char* name;
  std::function<double(double, double)> reference;
};

TEST(Expr, MultiArgumentFunctionsMatchCmath) {
  const Binary binaries[] = {
      {"atan2", [](double y, double x) { return std::atan2(y, x); }},
      {"atan", [](double y, double x) { return std::atan2(y, x); }},
      {"min", [](double a, double b) { return std::fmin(a, b); }},
      {"max", [](double a, double b) { return std::fmax(a, b); }},
      {"pow", [](double a, double b) { return std::pow(a, b); }},
      {"mod", [](double a, double b) { return a - b * std::floor(a / b); }},
      {"step", [](double edge, double x) { return x < edge ? 0.0 : 1.0; }},
  };
  const double inputs[] = {-2.5, -1.0, 0.0, 0.5, 1.0, 3.0};
  const std::vector<std::string> ab = {"a", "b"};
  for (const Binary& f : binaries) {
    const Expression e = Expression::parse(std::string(f.name) + "(a, b)", ab);
    for (double a : inputs) {
      for (double b : inputs) {
        SCOPED_TRACE(std::string(f.name) + "(" + std::to_string(a) + ", " + std::to_string(b) +
                     ")");
        const double values[] = {a, b};
        const double want = f.reference(a, b);
        const double got = e.eval(values);
        if (std::isnan(want)) {
          EXPECT_TRUE(std::isnan(got));
        } else {
          EXPECT_DOUBLE_EQ(got, want);
        }
      }
    }
  }
  // '^' and pow agree, including for negative bases.
  EXPECT_DOUBLE_EQ(evalAt("t^3", -2.0), std::pow(-2.0, 3.0));
  EXPECT_TRUE(std::isnan(evalAt("t^0.5", -2.0)));

  const std::vector<std::string> xyz = {"x", "y", "z"};
  const Expression clamp = Expression::parse("clamp(x, y, z)", xyz);
  const Expression mix = Expression::parse("mix(x, y, z)", xyz);
  const Expression smooth = Expression::parse("smoothstep(x, y, z)", xyz);
  for (double x : inputs) {
    for (double y : inputs) {
      for (double z : inputs) {
        const double values[] = {x, y, z};
        EXPECT_DOUBLE_EQ(clamp.eval(values), std::fmin(std::fmax(x, y), z));
        EXPECT_DOUBLE_EQ(mix.eval(values), x * (1 - z) + y * z);
        if (x == y) continue;  // smoothstep is undefined for equal edges
        const double s = std::fmin(std::fmax((z - x) / (y - x), 0.0), 1.0);
        EXPECT_DOUBLE_EQ(smooth.eval(values), s * s * (3 - 2 * s));
      }
    }
  }
}

TEST(Expr, VariableOrdering) {
  const double values[] = {5.0, 1.0};
  EXPECT_DOUBLE_EQ(Expression::parse("a - 2*b", {"a", "b"}).eval(values), 3.0);
  EXPECT_DOUBLE_EQ(Expression::parse("a - 2*b", {"b", "a"}).eval(values), -9.0);
  const double three[] = {1.0, 10.0, 100.0};
  const Expression e = Expression::parse("speed * time + phase", {"time", "speed", "phase"});
  EXPECT_DOUBLE_EQ(e.eval(three), 110.0);
  // Extra values are fine.
  EXPECT_DOUBLE_EQ(Expression::parse("a", {"a", "b"}).eval(values), 5.0);
}

TEST(Expr, UsesVariableAndIsConstant) {
  const Expression time = Expression::parse("sin(t)", kTime);
  EXPECT_TRUE(time.usesVariable(0));
  EXPECT_FALSE(time.isConstant());
  EXPECT_FALSE(time.usesVariable(1));
  EXPECT_FALSE(time.usesVariable(-1));

  const Expression constant = Expression::parse("pi * 2 + sqrt(4)", kTime);
  EXPECT_TRUE(constant.isConstant());
  EXPECT_FALSE(constant.usesVariable(0));
  EXPECT_DOUBLE_EQ(constant.eval({}), 2 * std::numbers::pi + 2);  // constants need no values

  const Expression second = Expression::parse("u + 1", {"t", "u"});
  EXPECT_FALSE(second.usesVariable(0));
  EXPECT_TRUE(second.usesVariable(1));
  EXPECT_FALSE(second.isConstant());

  // No algebraic simplification: t*0 still depends on t.
  EXPECT_TRUE(Expression::parse("t*0", kTime).usesVariable(0));
  EXPECT_EQ(Expression::parse("  sin(t) ", kTime).text(), "  sin(t) ");
}

TEST(Expr, EvalChecksValueCount) {
  const Expression e = Expression::parse("a + b", {"a", "b"});
  const double one[] = {1.0};
  EXPECT_THROW(e.eval(one), std::invalid_argument);
  EXPECT_THROW(e.eval({}), std::invalid_argument);
  // Only the variables actually used are required.
  EXPECT_DOUBLE_EQ(Expression::parse("a * 2", {"a", "b"}).eval(one), 2.0);
}

TEST(Expr, DefaultAndConstant) {
  const Expression zero;
  EXPECT_TRUE(zero.isConstant());
  EXPECT_DOUBLE_EQ(zero.eval({}), 0.0);
  EXPECT_EQ(zero.text(), "0");
  const Expression c = Expression::constant(2.5);
  EXPECT_TRUE(c.isConstant());
  EXPECT_DOUBLE_EQ(c.eval({}), 2.5);
  EXPECT_EQ(c.text(), "2.5");
  // Copies evaluate independently of the original.
  Expression copy = Expression::parse("t * 3", kTime);
  const Expression moved = std::move(copy);
  EXPECT_DOUBLE_EQ(moved.eval(std::vector<double>{2.0}), 6.0);
}

TEST(Expr, DeepExpressions) {
  // A long right-associative chain needs a deep evaluation stack (beyond the inline one).
  std::string chain = "t";
  for (int i = 0; i < 150; ++i) chain += "^t";
  EXPECT_DOUBLE_EQ(evalAt(chain, 1.0), 1.0);
  std::string sum = "t";
  for (int i = 0; i < 150; ++i) sum = "t+(" + sum + ")";
  EXPECT_DOUBLE_EQ(evalAt(sum, 2.0), 302.0);
  // Long flat chains do not recurse and are fine at any length.
  std::string flat = "t";
  for (int i = 0; i < 10000; ++i) flat += "+t";
  EXPECT_DOUBLE_EQ(evalAt(flat, 1.0), 10001.0);
  // Nesting is limited rather than overflowing the stack.
  const std::string deep(300, '(');
  expectError(deep + "1", 256, "expression is nested too deeply");
  expectError(std::string(100000, '-') + "1", 256, "expression is nested too deeply");
}

TEST(Expr, Errors) {
  expectError("", 0, "empty expression");
  expectError("   ", 0, "empty expression");
  expectError("1+", 2, "unexpected end of expression");
  expectError("sin(", 4, "unexpected end of expression");
  expectError("(1+2", 4, "expected ')'");
  expectError("(1 2)", 3, "expected ')'");
  expectError("min(1 2)", 6, "expected ',' or ')'");
  expectError("min(1", 5, "expected ')'");
  expectError("1 # 2", 2, "unexpected character '#'");
  expectError("t.5", 1, "expected an operator or end of expression, got '.5'");
  expectError("t . 5", 2, "unexpected character '.'");
  expectError("3 \xC3\x97 2", 2, "unexpected character '\xC3\x97'");
  expectError("3 \x01", 2, "unexpected character byte 0x01");
  expectError("1 2", 2, "expected an operator or end of expression, got '2'");
  expectError("2pi", 1, "expected an operator or end of expression, got 'pi'");
  expectError("1)", 1, "unmatched ')'");
  expectError("1+*2", 2, "expected a number, name or '(', got '*'");
  expectError("min(1,)", 6, "expected a number, name or '(', got ')'");
  expectError("()", 1, "expected a number, name or '(', got ')'");
  expectError("1e", 0, "invalid number '1e'");
  expectError("2*1e+", 2, "invalid number '1e+'");
  expectError("1e999", 0, "number out of range '1e999'");
  expectError("x + 1", 0, "unknown variable 'x' (known: t)");
  expectError("2 * x", 4, "unknown variable 'x' (known: t, u)", {"t", "u"});
  expectError("x", 0, "unknown variable 'x' (no variables are available here)", {});
  expectError("1 + tme", 4, "unknown variable 'tme' (did you mean 'time'?)", {"time"});
  expectError("tua", 0, "unknown variable 'tua' (did you mean 'tau'?)");
  expectError("sin", 0, "'sin' is a function; call it like sin(...)");
  expectError("sine(t)", 0, "unknown function 'sine' (did you mean 'sin'?)");
  expectError("1 + smoothstp(0, 1, t)", 4,
              "unknown function 'smoothstp' (did you mean 'smoothstep'?)");
  expectError("frobnicate(1)", 0, "unknown function 'frobnicate'");
  expectError("t(2)", 0, "unknown function 't' (did you mean 'tan'?)");
  // The misspelt name is reported before problems inside its arguments.
  expectError("sine(#)", 0, "unknown function 'sine' (did you mean 'sin'?)");
  expectError("clamp(t, 0)", 0, "function 'clamp' takes 3 arguments, got 2");
  expectError("1 + sqrt()", 4, "function 'sqrt' takes 1 argument, got 0");
  expectError("pow(2)", 0, "function 'pow' takes 2 arguments, got 1");
  expectError("atan(1, 2, 3)", 0, "function 'atan' takes 1 or 2 arguments, got 3");
}

TEST(Strings, Levenshtein) {
  EXPECT_EQ(util::levenshtein("", ""), 0);
  EXPECT_EQ(util::levenshtein("abc", ""), 3);
  EXPECT_EQ(util::levenshtein("", "abc"), 3);
  EXPECT_EQ(util::levenshtein("kitten", "sitting"), 3);
  EXPECT_EQ(util::levenshtein("sitting", "kitten"), 3);
  EXPECT_EQ(util::levenshtein("sphre", "sphere"), 1);
  EXPECT_EQ(util::levenshtein("flaw", "lawn"), 2);
  EXPECT_EQ(util::levenshtein("same", "same"), 0);
  EXPECT_EQ(util::levenshtein("Box", "box"), 1);
}

TEST(Strings, NearestName) {
  const std::vector<std::string> kinds = {"sphere", "box", "torus", "plane"};
  EXPECT_EQ(util::nearestName("sphre", kinds), "sphere");
  EXPECT_EQ(util::nearestName("bx", kinds), "box");
  EXPECT_EQ(util::nearestName("tors", kinds), "torus");
  EXPECT_EQ(util::nearestName("cylinder", kinds), "");
  EXPECT_EQ(util::nearestName("plane", kinds), "plane");
  EXPECT_EQ(util::nearestName("spheeeere", kinds), "");  // distance 3 > 2
  EXPECT_EQ(util::nearestName("spheeeere", kinds, 3), "sphere");
  EXPECT_EQ(util::nearestName("x", {"t"}), "");  // a total rewrite is no suggestion
  EXPECT_EQ(util::nearestName("r", {"rx"}), "rx");
  EXPECT_EQ(util::nearestName("ab", {"ax", "ay"}), "ax");  // ties go to the first...
  EXPECT_EQ(util::nearestName("tua", {"t", "tau"}), "tau");  // ...unless one is a swap away
  EXPECT_EQ(util::nearestName("sine", {"sin", "sinh"}), "sin");
  EXPECT_EQ(util::nearestName("abc", {"abx", "abc"}), "abc");  // but closer wins
  EXPECT_EQ(util::nearestName("", kinds), "");
  EXPECT_EQ(util::nearestName("box", {}), "");
}

}  // namespace
}  // namespace raymarch::expr
