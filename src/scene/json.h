/*
 * JSON parser for scene files that remembers where every value and key came from, so later
 * semantic errors can point at file:line:column. Accepts // and block comments.
 *
 *   raymarch::json::Value doc = raymarch::json::parse(text);   // throws json::ParseError
 *   if (const raymarch::json::Value* r = doc.find("radius"); r && r->isNumber()) use(r->number);
 *   else fail(raymarch::json::toString(doc.pos) + ": expected a number 'radius'");
 */
#pragma once

#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace raymarch::json {

// 1-based; column counts bytes (UTF-8 bytes) from the line start, a tab counts as 1.
// Only '\n' starts a new line (so "\r\n" files work); a leading BOM is not counted.
struct SourcePos {
  int line = 0;
  int column = 0;
  friend bool operator==(const SourcePos&, const SourcePos&) = default;
};

// "LINE:COL", the form used in every diagnostic.
std::string toString(SourcePos pos);

// what() returns "LINE:COL: message".
class ParseError : public std::runtime_error {
 public:
  ParseError(SourcePos pos, std::string message);
  SourcePos pos;
  std::string message;  // without the position
};

class Value {
 public:
  enum class Kind { Null, Bool, Number, String, Array, Object };
  struct Member;  // defined below, once Value is complete

  Kind kind = Kind::Null;
  SourcePos pos;  // first character of the value: the quote of strings, '[' / '{' of containers
  bool boolean = false;
  double number = 0.0;
  std::string string;            // decoded: escapes resolved, \uXXXX (incl. surrogates) as UTF-8
  std::vector<Value> items;      // arrays
  std::vector<Member> members;   // objects, in file order

  bool isNull() const { return kind == Kind::Null; }
  bool isBool() const { return kind == Kind::Bool; }
  bool isNumber() const { return kind == Kind::Number; }
  bool isString() const { return kind == Kind::String; }
  bool isArray() const { return kind == Kind::Array; }
  bool isObject() const { return kind == Kind::Object; }

  // Object member lookup; nullptr if absent or if this is not an object.
  const Value* find(std::string_view key) const;
  const Member* findMember(std::string_view key) const;

  // "null", "boolean", "number", "string", "array", "object".
  static const char* kindName(Kind k);
};

struct Value::Member {
  std::string key;
  SourcePos keyPos;  // the opening quote of the key
  Value value;
};

// Parses RFC 8259 JSON plus // line and block comments wherever whitespace may appear.
// No trailing commas, no duplicate keys, nesting depth at most kMaxDepth, strings must be UTF-8.
// Throws ParseError at the offending character with a message saying what was expected.
Value parse(std::string_view text);

inline constexpr int kMaxDepth = 256;

}  // namespace raymarch::json
