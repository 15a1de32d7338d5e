#include "scene/expr.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <utility>

#include "util/strings.h"

namespace raymarch::expr {

ExprError::ExprError(int off, std::string msg)
    : std::runtime_error(msg), offset(off), message(std::move(msg)) {}

// Grouped by arity so Compiler::arity is two comparisons.
enum class Expression::Op : std::uint8_t {
  Const, Var,
  // unary
  Neg, Sin, Cos, Tan, Asin, Acos, Atan, Sinh, Cosh, Tanh, Exp, Log, Log2, Sqrt, Abs, Sign, Floor,
  Ceil, Fract, Round, Radians, Degrees,
  // binary
  Add, Sub, Mul, Div, Rem, Pow, Atan2, Min, Max, Mod, Step,
  // ternary
  Clamp, Mix, Smoothstep,
};

namespace {

constexpr int kMaxDepth = 256;     // bounds parser recursion on hostile input like "((((...";
constexpr int kInlineStack = 64;   // eval stack on the C++ stack up to this depth

bool isDigit(char c) { return c >= '0' && c <= '9'; }
bool isNameStart(char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_'; }
bool isNameChar(char c) { return isNameStart(c) || isDigit(c); }

struct Constant {
  const char* name;
  double value;
};
constexpr Constant kConstants[] = {
    {"pi", std::numbers::pi},
    {"tau", 2.0 * std::numbers::pi},
    {"e", std::numbers::e},
};

}  // namespace

class Expression::Compiler {
 public:
  Compiler(std::string_view text, const std::vector<std::string>& variables)
      : text_(text), variables_(variables) {}

  std::vector<Instr> compile() {
    next();
    if (tok_.kind == Tok::End) fail(0, "empty expression");
    parseSum();
    if (tok_.kind == Tok::RParen) fail(tok_.offset, "unmatched ')'");
    if (tok_.kind != Tok::End) {
      fail(tok_.offset, "expected an operator or end of expression, got '" + tokenText() + "'");
    }
    return std::move(code_);
  }

  static int arity(Op op) {
    if (op >= Op::Clamp) return 3;
    if (op >= Op::Add) return 2;
    return 1;
  }

  static double apply(Op op, const double* a) {
    switch (op) {
      case Op::Const:
      case Op::Var: return 0.0;  // never dispatched here
      case Op::Neg: return -a[0];
      case Op::Sin: return std::sin(a[0]);
      case Op::Cos: return std::cos(a[0]);
      case Op::Tan: return std::tan(a[0]);
      case Op::Asin: return std::asin(a[0]);
      case Op::Acos: return std::acos(a[0]);
      case Op::Atan: return std::atan(a[0]);
      case Op::Sinh: return std::sinh(a[0]);
      case Op::Cosh: return std::cosh(a[0]);
      case Op::Tanh: return std::tanh(a[0]);
      case Op::Exp: return std::exp(a[0]);
      case Op::Log: return std::log(a[0]);
      case Op::Log2: return std::log2(a[0]);
      case Op::Sqrt: return std::sqrt(a[0]);
      case Op::Abs: return std::fabs(a[0]);
      case Op::Sign: return a[0] > 0.0 ? 1.0 : (a[0] < 0.0 ? -1.0 : a[0]);  // keeps 0, -0, NaN
      case Op::Floor: return std::floor(a[0]);
      case Op::Ceil: return std::ceil(a[0]);
      case Op::Fract: return a[0] - std::floor(a[0]);
      case Op::Round: return std::round(a[0]);
      case Op::Radians: return a[0] * (std::numbers::pi / 180.0);
      case Op::Degrees: return a[0] * (180.0 / std::numbers::pi);
      case Op::Add: return a[0] + a[1];
      case Op::Sub: return a[0] - a[1];
      case Op::Mul: return a[0] * a[1];
      case Op::Div: return a[0] / a[1];
      case Op::Rem: return std::fmod(a[0], a[1]);
      case Op::Pow: return std::pow(a[0], a[1]);
      case Op::Atan2: return std::atan2(a[0], a[1]);
      case Op::Min: return std::fmin(a[0], a[1]);
      case Op::Max: return std::fmax(a[0], a[1]);
      case Op::Mod: return a[0] - a[1] * std::floor(a[0] / a[1]);  // GLSL: sign follows b
      case Op::Step: return a[1] < a[0] ? 0.0 : 1.0;
      case Op::Clamp: return std::fmin(std::fmax(a[0], a[1]), a[2]);
      case Op::Mix: return a[0] * (1.0 - a[2]) + a[1] * a[2];
      case Op::Smoothstep: {
        const double x = std::fmin(std::fmax((a[2] - a[0]) / (a[1] - a[0]), 0.0), 1.0);
        return x * x * (3.0 - 2.0 * x);
      }
    }
    return 0.0;
  }

  static double run(const Instr* code, std::size_t count, const double* values, double* stack) {
    double* sp = stack;  // next free slot
    for (std::size_t i = 0; i < count; ++i) {
      const Instr& in = code[i];
      switch (in.op) {
        // The hottest ops get their own cases; everything else goes through apply.
        case Op::Const: *sp++ = in.value; break;
        case Op::Var: *sp++ = values[in.index]; break;
        case Op::Add: sp[-2] += sp[-1], --sp; break;
        case Op::Sub: sp[-2] -= sp[-1], --sp; break;
        case Op::Mul: sp[-2] *= sp[-1], --sp; break;
        case Op::Div: sp[-2] /= sp[-1], --sp; break;
        case Op::Neg: sp[-1] = -sp[-1]; break;
        default: {
          sp -= arity(in.op);
          *sp = apply(in.op, sp);
          ++sp;
        }
      }
    }
    return stack[0];
  }

  static int maxStackDepth(const std::vector<Instr>& code) {
    int depth = 0;
    int deepest = 0;
    for (const Instr& in : code) {
      depth += (in.op == Op::Const || in.op == Op::Var) ? 1 : 1 - arity(in.op);
      deepest = std::max(deepest, depth);
    }
    return deepest;
  }

 private:
  enum class Tok { End, Number, Name, Plus, Minus, Star, Slash, Percent, Caret, LParen, RParen,
                   Comma };
  struct Token {
    Tok kind = Tok::End;
    int offset = 0;
    int length = 0;
    double number = 0.0;
  };
  struct Function {
    const char* name;
    Op op;
    int arity;
  };
  // One row per (name, arity); atan appears twice for GLSL's atan(y, x).
  static constexpr Function kFunctions[] = {
      {"sin", Op::Sin, 1},       {"cos", Op::Cos, 1},       {"tan", Op::Tan, 1},
      {"asin", Op::Asin, 1},     {"acos", Op::Acos, 1},     {"atan", Op::Atan, 1},
      {"atan", Op::Atan2, 2},    {"atan2", Op::Atan2, 2},   {"sinh", Op::Sinh, 1},
      {"cosh", Op::Cosh, 1},     {"tanh", Op::Tanh, 1},     {"exp", Op::Exp, 1},
      {"log", Op::Log, 1},       {"log2", Op::Log2, 1},     {"sqrt", Op::Sqrt, 1},
      {"abs", Op::Abs, 1},       {"sign", Op::Sign, 1},     {"floor", Op::Floor, 1},
      {"ceil", Op::Ceil, 1},     {"fract", Op::Fract, 1},   {"round", Op::Round, 1},
      {"min", Op::Min, 2},       {"max", Op::Max, 2},       {"pow", Op::Pow, 2},
      {"mod", Op::Mod, 2},       {"clamp", Op::Clamp, 3},   {"mix", Op::Mix, 3},
      {"step", Op::Step, 2},     {"smoothstep", Op::Smoothstep, 3},
      {"radians", Op::Radians, 1}, {"degrees", Op::Degrees, 1},
  };

  std::string_view text_;
  const std::vector<std::string>& variables_;
  std::size_t pos_ = 0;  // lexer position, just past tok_
  Token tok_;
  int depth_ = 0;
  std::vector<Instr> code_;

  [[noreturn]] static void fail(int offset, std::string message) {
    throw ExprError(offset, std::move(message));
  }

  std::string tokenText() const {
    return std::string(text_.substr(static_cast<std::size_t>(tok_.offset),
                                    static_cast<std::size_t>(tok_.length)));
  }

  static bool isFunctionName(std::string_view name) {
    for (const Function& f : kFunctions) {
      if (name == f.name) return true;
    }
    return false;
  }

  // Lexes lazily so errors come out in left-to-right order.
  void next() {
    while (pos_ < text_.size() &&
           (text_[pos_] == ' ' || text_[pos_] == '\t' || text_[pos_] == '\n' ||
            text_[pos_] == '\r')) {
      ++pos_;
    }
    tok_ = Token{};
    tok_.offset = static_cast<int>(pos_);
    if (pos_ >= text_.size()) return;
    const char c = text_[pos_];
    if (isDigit(c) || (c == '.' && pos_ + 1 < text_.size() && isDigit(text_[pos_ + 1]))) {
      lexNumber();
      return;
    }
    if (isNameStart(c)) {
      std::size_t end = pos_;
      while (end < text_.size() && isNameChar(text_[end])) ++end;
      tok_.kind = Tok::Name;
      tok_.length = static_cast<int>(end - pos_);
      pos_ = end;
      return;
    }
    tok_.length = 1;
    switch (c) {
      case '+': tok_.kind = Tok::Plus; break;
      case '-': tok_.kind = Tok::Minus; break;
      case '*': tok_.kind = Tok::Star; break;
      case '/': tok_.kind = Tok::Slash; break;
      case '%': tok_.kind = Tok::Percent; break;
      case '^': tok_.kind = Tok::Caret; break;
      case '(': tok_.kind = Tok::LParen; break;
      case ')': tok_.kind = Tok::RParen; break;
      case ',': tok_.kind = Tok::Comma; break;
      default: fail(tok_.offset, "unexpected character " + describeChar(pos_));
    }
    ++pos_;
  }

  std::string describeChar(std::size_t at) const {
    const auto c = static_cast<unsigned char>(text_[at]);
    if (c >= 0x20 && c < 0x7F) return std::string("'") + text_[at] + "'";
    if (c >= 0xC0) {
      // Show a whole UTF-8 character such as '×' rather than its first byte.
      std::size_t end = at + 1;
      while (end < text_.size() && end < at + 4 &&
             (static_cast<unsigned char>(text_[end]) & 0xC0) == 0x80) {
        ++end;
      }
      // Appending (not "'" + str) sidesteps a false -Wrestrict in g++ 12 at -O3.
      std::string quoted = "'";
      quoted.append(text_.substr(at, end - at));
      quoted += '\'';
      return quoted;
    }
    char buf[16];
    std::snprintf(buf, sizeof buf, "byte 0x%02X", static_cast<unsigned>(c));
    return buf;
  }

  void lexNumber() {
    const std::size_t begin = pos_;
    std::size_t p = pos_;
    while (p < text_.size() && isDigit(text_[p])) ++p;
    if (p < text_.size() && text_[p] == '.') {
      ++p;
      while (p < text_.size() && isDigit(text_[p])) ++p;
    }
    if (p < text_.size() && (text_[p] == 'e' || text_[p] == 'E')) {
      std::size_t q = p + 1;
      if (q < text_.size() && (text_[q] == '+' || text_[q] == '-')) ++q;
      if (q >= text_.size() || !isDigit(text_[q])) {
        // "1e" is a malformed exponent, not 1 times the constant e.
        fail(static_cast<int>(begin),
             "invalid number '" + std::string(text_.substr(begin, q - begin)) + "'");
      }
      while (q < text_.size() && isDigit(text_[q])) ++q;
      p = q;
    }
    // from_chars rejects a leading '.', and "1." is fine in GLSL, so hand it a clean form.
    const std::string_view written = text_.substr(begin, p - begin);
    std::string digits(written);
    if (digits.front() == '.') digits.insert(digits.begin(), '0');
    double value = 0.0;
    const auto result = std::from_chars(digits.data(), digits.data() + digits.size(), value);
    if (result.ec == std::errc::result_out_of_range) {
      fail(static_cast<int>(begin), "number out of range '" + std::string(written) + "'");
    }
    if (result.ec != std::errc() || result.ptr != digits.data() + digits.size()) {
      fail(static_cast<int>(begin), "invalid number '" + std::string(written) + "'");
    }
    tok_.kind = Tok::Number;
    tok_.length = static_cast<int>(p - begin);
    tok_.number = value;
    pos_ = p;
  }

  void emitConst(double value) { code_.push_back(Instr{Op::Const, 0, value}); }

  // Folds the op when all its operands are constants. In postfix, if the last n instructions
  // are all Const, they are exactly the n operands, since each Const is a whole operand.
  void emitOp(Op op) {
    const int n = arity(op);
    bool folded = code_.size() >= static_cast<std::size_t>(n);
    for (int i = 1; folded && i <= n; ++i) folded = code_[code_.size() - i].op == Op::Const;
    if (!folded) {
      code_.push_back(Instr{op, 0, 0.0});
      return;
    }
    double args[3];
    for (int i = 0; i < n; ++i) args[i] = code_[code_.size() - n + i].value;
    code_.resize(code_.size() - n);
    emitConst(apply(op, args));
  }

  // sum := product (('+' | '-') product)*
  void parseSum() {
    parseProduct();
    while (tok_.kind == Tok::Plus || tok_.kind == Tok::Minus) {
      const Op op = tok_.kind == Tok::Plus ? Op::Add : Op::Sub;
      next();
      parseProduct();
      emitOp(op);
    }
  }

  // product := unary (('*' | '/' | '%') unary)*
  void parseProduct() {
    parseUnary();
    while (tok_.kind == Tok::Star || tok_.kind == Tok::Slash || tok_.kind == Tok::Percent) {
      const Op op = tok_.kind == Tok::Star ? Op::Mul : tok_.kind == Tok::Slash ? Op::Div : Op::Rem;
      next();
      parseUnary();
      emitOp(op);
    }
  }

  // unary := ('-' | '+') unary | power. All recursion passes through here, so depth is bounded.
  void parseUnary() {
    if (++depth_ > kMaxDepth) fail(tok_.offset, "expression is nested too deeply");
    if (tok_.kind == Tok::Minus) {
      next();
      parseUnary();
      emitOp(Op::Neg);
    } else if (tok_.kind == Tok::Plus) {
      next();
      parseUnary();
    } else {
      parsePower();
    }
    --depth_;
  }

  // power := primary ('^' unary)?   -- right-associative via the recursion into unary
  void parsePower() {
    parsePrimary();
    if (tok_.kind == Tok::Caret) {
      next();
      parseUnary();
      emitOp(Op::Pow);
    }
  }

  void parsePrimary() {
    switch (tok_.kind) {
      case Tok::Number:
        emitConst(tok_.number);
        next();
        return;
      case Tok::LParen:
        next();
        parseSum();
        if (tok_.kind != Tok::RParen) fail(tok_.offset, "expected ')'");
        next();
        return;
      case Tok::Name:
        parseName();
        return;
      case Tok::End:
        fail(tok_.offset, "unexpected end of expression");
      default:
        fail(tok_.offset,
             "expected a number, name or '(', got '" + tokenText() + "'");
    }
  }

  void parseName() {
    const int offset = tok_.offset;
    const std::string name = tokenText();
    next();
    if (tok_.kind == Tok::LParen) {
      parseCall(name, offset);
      return;
    }
    for (std::size_t i = 0; i < variables_.size(); ++i) {
      if (variables_[i] == name) {
        code_.push_back(Instr{Op::Var, static_cast<std::int32_t>(i), 0.0});
        return;
      }
    }
    for (const Constant& c : kConstants) {
      if (name == c.name) {
        emitConst(c.value);
        return;
      }
    }
    if (isFunctionName(name)) {
      fail(offset, "'" + name + "' is a function; call it like " + name + "(...)");
    }
    std::vector<std::string> candidates = variables_;
    for (const Constant& c : kConstants) candidates.emplace_back(c.name);
    const std::string suggestion = util::nearestName(name, candidates);
    std::string message = "unknown variable '" + name + "'";
    if (!suggestion.empty()) {
      message += " (did you mean '" + suggestion + "'?)";
    } else if (variables_.empty()) {
      message += " (no variables are available here)";
    } else {
      message += " (known: ";
      for (std::size_t i = 0; i < variables_.size(); ++i) {
        message += (i ? ", " : "") + variables_[i];
      }
      message += ")";
    }
    fail(offset, message);
  }

  void parseCall(const std::string& name, int offset) {
    // Check the name before the arguments so a misspelt function is the error reported.
    if (!isFunctionName(name)) {
      std::vector<std::string> names;
      for (const Function& f : kFunctions) names.emplace_back(f.name);
      const std::string suggestion = util::nearestName(name, names);
      std::string message = "unknown function '" + name + "'";
      if (!suggestion.empty()) message += " (did you mean '" + suggestion + "'?)";
      fail(offset, message);
    }
    next();  // '('
    int count = 0;
    if (tok_.kind != Tok::RParen) {
      while (true) {
        parseSum();
        ++count;
        if (tok_.kind == Tok::Comma) {
          next();
          continue;
        }
        if (tok_.kind == Tok::RParen) break;
        fail(tok_.offset, tok_.kind == Tok::End ? "expected ')'" : "expected ',' or ')'");
      }
    }
    next();  // ')'
    std::string expected;  // "1", "1 or 2"
    for (const Function& f : kFunctions) {
      if (name != f.name) continue;
      if (f.arity == count) {
        emitOp(f.op);
        return;
      }
      expected += (expected.empty() ? "" : " or ") + std::to_string(f.arity);
    }
    fail(offset, "function '" + name + "' takes " + expected +
                     (expected == "1" ? " argument" : " arguments") + ", got " +
                     std::to_string(count));
  }
};

Expression::Expression() : text_("0"), code_{Instr{Op::Const, 0, 0.0}} {}

Expression Expression::parse(std::string_view text, const std::vector<std::string>& variables) {
  Expression e;
  e.text_ = std::string(text);
  e.code_ = Compiler(text, variables).compile();
  e.usesVariable_.assign(variables.size(), false);
  e.valuesNeeded_ = 0;
  for (const Instr& in : e.code_) {
    if (in.op != Op::Var) continue;
    e.usesVariable_[static_cast<std::size_t>(in.index)] = true;
    e.valuesNeeded_ = std::max(e.valuesNeeded_, in.index + 1);
  }
  e.maxStack_ = Compiler::maxStackDepth(e.code_);
  return e;
}

Expression Expression::constant(double value) {
  Expression e;
  e.code_[0].value = value;
  char buf[32];
  const auto result = std::to_chars(buf, buf + sizeof buf, value);
  e.text_.assign(buf, result.ptr);
  return e;
}

double Expression::eval(std::span<const double> values) const {
  if (values.size() < static_cast<std::size_t>(valuesNeeded_)) {
    throw std::invalid_argument("expression '" + text_ + "' needs " +
                                std::to_string(valuesNeeded_) + " variable values, got " +
                                std::to_string(values.size()));
  }
  if (maxStack_ <= kInlineStack) {
    double stack[kInlineStack];
    return Compiler::run(code_.data(), code_.size(), values.data(), stack);
  }
  std::vector<double> stack(static_cast<std::size_t>(maxStack_));  // rare: very deep nesting
  return Compiler::run(code_.data(), code_.size(), values.data(), stack.data());
}

bool Expression::usesVariable(int index) const {
  return index >= 0 && static_cast<std::size_t>(index) < usesVariable_.size() &&
         usesVariable_[static_cast<std::size_t>(index)];
}

bool Expression::isConstant() const { return valuesNeeded_ == 0; }

const std::string& Expression::text() const { return text_; }

namespace {

std::string glslFloat(double value) {
  if (std::isnan(value)) return "uintBitsToFloat(0x7fc00000u)";
  if (std::isinf(value)) return value > 0 ? "uintBitsToFloat(0x7f800000u)" : "uintBitsToFloat(0xff800000u)";
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.9g", value);
  std::string text = buffer;
  if (text.find_first_of(".e") == std::string::npos) text += ".0";
  return value < 0 ? "(" + text + ")" : text;
}

}  // namespace

std::string Expression::toGlsl(std::span<const std::string> variables) const {
  std::vector<std::string> stack;
  auto pop = [&stack]() {
    std::string top = std::move(stack.back());
    stack.pop_back();
    return top;
  };
  for (std::size_t i = 0; i < code_.size(); ++i) {
    const Instr& in = code_[i];
    if (in.op == Op::Const) {
      stack.push_back(glslFloat(in.value));
      continue;
    }
    if (in.op == Op::Var) {
      stack.push_back(variables[static_cast<std::size_t>(in.index)]);
      continue;
    }
    const int n = Compiler::arity(in.op);
    std::string a[3];
    for (int k = n - 1; k >= 0; --k) a[k] = pop();
    auto call = [&](const char* name) {
      std::string text = std::string(name) + "(" + a[0];
      for (int k = 1; k < n; ++k) text += ", " + a[k];
      return text + ")";
    };
    std::string out;
    switch (in.op) {
      case Op::Neg: out = "(-" + a[0] + ")"; break;
      case Op::Sin: out = call("sin"); break;
      case Op::Cos: out = call("cos"); break;
      case Op::Tan: out = call("tan"); break;
      case Op::Asin: out = call("asin"); break;
      case Op::Acos: out = call("acos"); break;
      case Op::Atan: out = call("atan"); break;
      case Op::Sinh: out = call("sinh"); break;
      case Op::Cosh: out = call("cosh"); break;
      case Op::Tanh: out = call("tanh"); break;
      case Op::Exp: out = call("exp"); break;
      case Op::Log: out = call("log"); break;
      case Op::Log2: out = call("log2"); break;
      case Op::Sqrt: out = call("sqrt"); break;
      case Op::Abs: out = call("abs"); break;
      case Op::Sign: out = call("sign"); break;
      case Op::Floor: out = call("floor"); break;
      case Op::Ceil: out = call("ceil"); break;
      case Op::Fract: out = call("fract"); break;
      case Op::Round: out = "(sign(" + a[0] + ") * floor(abs(" + a[0] + ") + 0.5))"; break;  // half away from 0
      case Op::Radians: out = call("radians"); break;
      case Op::Degrees: out = call("degrees"); break;
      case Op::Add: out = "(" + a[0] + " + " + a[1] + ")"; break;
      case Op::Sub: out = "(" + a[0] + " - " + a[1] + ")"; break;
      case Op::Mul: out = "(" + a[0] + " * " + a[1] + ")"; break;
      case Op::Div: out = "(" + a[0] + " / " + a[1] + ")"; break;
      case Op::Rem: out = "(" + a[0] + " - " + a[1] + " * trunc(" + a[0] + " / " + a[1] + "))"; break;
      case Op::Pow: {
        // GLSL's pow is undefined for a negative base: whole exponents multiply out.
        const Instr& exponent = code_[i - 1];
        const double e = exponent.value;
        if (exponent.op == Op::Const && e == std::floor(e) && std::abs(e) <= 8.0 && e != 0.0) {
          std::string product = a[0];
          for (int k = 1; k < static_cast<int>(std::abs(e)); ++k) product += " * " + a[0];
          out = e > 0 ? "(" + product + ")" : "(1.0 / (" + product + "))";
        } else {
          out = call("pow");
        }
        break;
      }
      case Op::Atan2: out = call("atan"); break;
      case Op::Min: out = call("min"); break;
      case Op::Max: out = call("max"); break;
      case Op::Mod: out = call("mod"); break;
      case Op::Step: out = call("step"); break;
      case Op::Clamp: out = call("clamp"); break;
      case Op::Mix: out = call("mix"); break;
      case Op::Smoothstep: out = call("smoothstep"); break;
      default: out = "0.0"; break;
    }
    stack.push_back(std::move(out));
  }
  return stack.empty() ? "0.0" : stack.back();
}

}  // namespace raymarch::expr
