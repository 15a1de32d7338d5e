/*
 * Tiny numeric expression language for animated scene values ("sin(t)/2+0.5"). Text is compiled
 * once into flat postfix code with constants folded; eval does no parsing or allocation.
 *
 *   auto e = raymarch::expr::Expression::parse("mix(1, 2, smoothstep(0, 3, t))", {"t"});
 *   const double values[] = {1.5};
 *   double radius = e.eval(values);  // ExprError from parse carries a byte offset
 */
#pragma once

#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace raymarch::expr {

// what() == message.
class ExprError : public std::runtime_error {
 public:
  ExprError(int offset, std::string message);
  int offset;  // 0-based byte offset into the expression text where the problem is
  std::string message;
};

// Grammar, loosest first: + -, then * / % (% is fmod), then unary + -, then ^ (power,
// right-associative, so -2^2 == -4 and 2^-1 == 0.5). Names are variables (which shadow the
// constants pi, tau, e) or GLSL-style function calls: sin cos tan asin acos atan atan(y,x)
// atan2 sinh cosh tanh exp log log2 sqrt abs sign floor ceil fract round min max pow mod clamp
// mix step smoothstep radians degrees.
class Expression {
 public:
  // The constant 0, so Expression can sit in default-constructed structs.
  Expression();

  // `variables` names the variables the text may use; eval gets their values in the same order.
  // Throws ExprError.
  static Expression parse(std::string_view text, const std::vector<std::string>& variables);

  // An expression that always yields `value` (for plain numbers in scene files).
  static Expression constant(double value);

  // `values` must hold at least every variable the expression uses (throws otherwise).
  double eval(std::span<const double> values) const;

  // The same computation as GLSL source: `variables[i]` is the GLSL text of variable i.
  // Matches eval() up to float precision (GLSL computes in float, eval in double).
  std::string toGlsl(std::span<const std::string> variables) const;

  bool usesVariable(int index) const;  // e.g. does it depend on time
  bool isConstant() const;             // uses no variable
  const std::string& text() const;

 private:
  enum class Op : std::uint8_t;  // defined in expr.cpp
  struct Instr {
    Op op;
    std::int32_t index;  // variable index for Op::Var
    double value;        // constant for Op::Const
  };
  class Compiler;  // parser + code generator, in expr.cpp

  std::string text_;
  std::vector<Instr> code_;        // postfix
  std::vector<bool> usesVariable_;
  int valuesNeeded_ = 0;           // highest used variable index + 1
  int maxStack_ = 1;
};

}  // namespace raymarch::expr
