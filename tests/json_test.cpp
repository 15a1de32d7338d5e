#include "scene/json.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace raymarch::json {
namespace {

// Parses `text`, which must fail, and checks where and why.
void expectError(std::string_view text, int line, int column, const std::string& message) {
  SCOPED_TRACE(std::string(text));
  try {
    parse(text);
    ADD_FAILURE() << "expected ParseError '" << message << "'";
  } catch (const ParseError& e) {
    EXPECT_EQ(e.message, message);
    EXPECT_EQ(e.pos.line, line);
    EXPECT_EQ(e.pos.column, column);
    EXPECT_EQ(std::string(e.what()),
              std::to_string(line) + ":" + std::to_string(column) + ": " + message);
  }
}

TEST(Json, Scalars) {
  EXPECT_TRUE(parse("null").isNull());
  const Value t = parse("true");
  ASSERT_TRUE(t.isBool());
  EXPECT_TRUE(t.boolean);
  const Value f = parse(" false ");
  ASSERT_TRUE(f.isBool());
  EXPECT_FALSE(f.boolean);
  EXPECT_EQ(f.pos, (SourcePos{1, 2}));
  const Value s = parse("\"hi\"");
  ASSERT_TRUE(s.isString());
  EXPECT_EQ(s.string, "hi");
}

TEST(Json, Numbers) {
  EXPECT_DOUBLE_EQ(parse("0").number, 0.0);
  EXPECT_DOUBLE_EQ(parse("-0.5").number, -0.5);
  EXPECT_DOUBLE_EQ(parse("12.25e2").number, 1225.0);
  EXPECT_DOUBLE_EQ(parse("1E-3").number, 0.001);
  EXPECT_DOUBLE_EQ(parse("1e+2").number, 100.0);
  EXPECT_DOUBLE_EQ(parse("123456789").number, 123456789.0);
  EXPECT_TRUE(parse("-0").isNumber());
  EXPECT_TRUE(std::signbit(parse("-0").number));
  // Underflow rounds to zero; overflow is an error.
  EXPECT_EQ(parse("1e-400").number, 0.0);
  EXPECT_TRUE(std::signbit(parse("-1e-400").number));
  EXPECT_EQ(parse("0.000001e-399").number, 0.0);
  EXPECT_DOUBLE_EQ(parse("4.9e-324").number, 4.9e-324);
  expectError("1e400", 1, 1, "number out of range '1e400'");
  EXPECT_EQ(parse("[1, 100000e-100000000000000000000000]").items[1].number, 0.0);
  expectError("[1e99999999999999999999]", 1, 2, "number out of range '1e99999999999999999999'");
}

TEST(Json, InvalidNumbers) {
  expectError("01", 1, 1, "invalid number '01'");
  expectError("1.", 1, 1, "invalid number '1.'");
  expectError(".5", 1, 1, "expected a value, got '.'");
  expectError("-", 1, 1, "invalid number '-'");
  expectError("[1, -x]", 1, 5, "invalid number '-x'");
  expectError("+1", 1, 1, "expected a value, got '+'");
  expectError("1e", 1, 1, "invalid number '1e'");
  expectError("1e+", 1, 1, "invalid number '1e+'");
  expectError("\n  1.5x", 2, 3, "invalid number '1.5x'");
  expectError("-Infinity", 1, 1, "invalid number '-Infinity'");
  expectError("NaN", 1, 1, "invalid literal 'NaN' (JSON has no NaN or Infinity)");
  expectError("0x10", 1, 1, "invalid number '0x10'");
}

TEST(Json, Literals) {
  expectError("True", 1, 1, "invalid literal 'True' (did you mean 'true'?)");
  expectError("[nul]", 1, 2, "invalid literal 'nul' (strings must be in double quotes)");
  expectError("{\"a\": sphere}", 1, 7,
              "invalid literal 'sphere' (strings must be in double quotes)");
  expectError("truex", 1, 1, "invalid literal 'truex' (strings must be in double quotes)");
}

TEST(Json, PositionsAcrossLinesAndComments) {
  const std::string text =
      "// scene\n"                  // line 1
      "{\n"                         // line 2
      "  \"radius\": 1.5,\n"        // line 3
      "  /* a block\n"              // line 4
      "     comment */ \"list\": [true, /* x */ null],\n"  // line 5
      "\t\"obj\": {\"k\": \"v\"} // trailing\n"            // line 6
      "}\n";
  const Value v = parse(text);
  ASSERT_TRUE(v.isObject());
  EXPECT_EQ(v.pos, (SourcePos{2, 1}));
  ASSERT_EQ(v.members.size(), 3u);

  EXPECT_EQ(v.members[0].key, "radius");
  EXPECT_EQ(v.members[0].keyPos, (SourcePos{3, 3}));
  EXPECT_EQ(v.members[0].value.pos, (SourcePos{3, 13}));
  EXPECT_DOUBLE_EQ(v.members[0].value.number, 1.5);

  EXPECT_EQ(v.members[1].key, "list");
  EXPECT_EQ(v.members[1].keyPos, (SourcePos{5, 17}));
  const Value& list = v.members[1].value;
  ASSERT_TRUE(list.isArray());
  EXPECT_EQ(list.pos, (SourcePos{5, 25}));
  ASSERT_EQ(list.items.size(), 2u);
  EXPECT_EQ(list.items[0].pos, (SourcePos{5, 26}));
  EXPECT_EQ(list.items[1].pos, (SourcePos{5, 40}));
  EXPECT_TRUE(list.items[1].isNull());

  // A tab counts as one column.
  EXPECT_EQ(v.members[2].keyPos, (SourcePos{6, 2}));
  const Value& obj = v.members[2].value;
  EXPECT_EQ(obj.pos, (SourcePos{6, 9}));
  ASSERT_EQ(obj.members.size(), 1u);
  EXPECT_EQ(obj.members[0].keyPos, (SourcePos{6, 10}));
  EXPECT_EQ(obj.members[0].value.pos, (SourcePos{6, 15}));
  EXPECT_EQ(obj.members[0].value.string, "v");
}

TEST(Json, ColumnsCountUtf8Bytes) {
  // "é" is two bytes, so the value after it starts two columns later than its glyph count.
  const Value v = parse("[\"\xC3\xA9\", 7]");
  ASSERT_EQ(v.items.size(), 2u);
  EXPECT_EQ(v.items[0].string, "\xC3\xA9");
  EXPECT_EQ(v.items[1].pos, (SourcePos{1, 8}));
}

TEST(Json, CrLfLineEndings) {
  const Value v = parse("{\r\n  \"a\": 1\r\n}");
  ASSERT_EQ(v.members.size(), 1u);
  EXPECT_EQ(v.members[0].keyPos, (SourcePos{2, 3}));
  EXPECT_EQ(v.members[0].value.pos, (SourcePos{2, 8}));
}

TEST(Json, FindAndMembersInOrder) {
  const Value v = parse("{\"b\": 1, \"a\": [2], \"c\": {}}");
  ASSERT_EQ(v.members.size(), 3u);
  EXPECT_EQ(v.members[0].key, "b");
  EXPECT_EQ(v.members[1].key, "a");
  EXPECT_EQ(v.members[2].key, "c");
  ASSERT_NE(v.find("a"), nullptr);
  EXPECT_TRUE(v.find("a")->isArray());
  EXPECT_DOUBLE_EQ(v.find("a")->items[0].number, 2.0);
  EXPECT_EQ(v.find("z"), nullptr);
  const Value::Member* m = v.findMember("c");
  ASSERT_NE(m, nullptr);
  EXPECT_EQ(m->keyPos, (SourcePos{1, 20}));
  EXPECT_TRUE(m->value.isObject());
  // find on a non-object is simply absent.
  EXPECT_EQ(v.find("a")->find("a"), nullptr);
  EXPECT_EQ(parse("[]").findMember("x"), nullptr);
}

TEST(Json, KindNames) {
  EXPECT_STREQ(Value::kindName(Value::Kind::Null), "null");
  EXPECT_STREQ(Value::kindName(Value::Kind::Bool), "boolean");
  EXPECT_STREQ(Value::kindName(Value::Kind::Number), "number");
  EXPECT_STREQ(Value::kindName(Value::Kind::String), "string");
  EXPECT_STREQ(Value::kindName(Value::Kind::Array), "array");
  EXPECT_STREQ(Value::kindName(Value::Kind::Object), "object");
  EXPECT_EQ(toString(SourcePos{12, 34}), "12:34");
}

TEST(Json, Escapes) {
  const Value v = parse(R"("a\"b\\c\/d\b\f\n\r\t\u0041\u00e9\u20AC")");
  EXPECT_EQ(v.string, "a\"b\\c/d\b\f\n\r\tA\xC3\xA9\xE2\x82\xAC");
  // Surrogate pair U+1F600 becomes a 4-byte UTF-8 sequence.
  EXPECT_EQ(parse(R"("\uD83D\uDE00")").string, "\xF0\x9F\x98\x80");
  EXPECT_EQ(parse(R"("x\ud834\udd1ey")").string, "x\xF0\x9D\x84\x9Ey");
  // \u0000 is a real NUL inside the string.
  const Value nul = parse(R"("a\u0000b")");
  EXPECT_EQ(nul.string.size(), 3u);
  EXPECT_EQ(nul.string[1], '\0');
  // Raw UTF-8 passes through unchanged.
  EXPECT_EQ(parse("\"\xE2\x82\xAC\xF0\x9F\x98\x80\"").string, "\xE2\x82\xAC\xF0\x9F\x98\x80");
}

TEST(Json, StringErrors) {
  expectError("\"abc", 1, 1, "unterminated string");
  expectError("[1,\n  \"abc\n]", 2, 3, "unterminated string");
  expectError("\"abc\\", 1, 1, "unterminated string");
  expectError("\"a\tb\"", 1, 3, "control character in string");
  expectError("\"a\x01\"", 1, 3, "control character in string");
  expectError(R"("ab\q")", 1, 4, R"(invalid escape '\q' in string)");
  expectError(R"("\u12G4")", 1, 2, R"(invalid \u escape (expected 4 hex digits))");
  expectError(R"("\u12")", 1, 2, R"(invalid \u escape (expected 4 hex digits))");
  expectError(R"("x\uD83D")", 1, 3, R"(unpaired surrogate '\uD83D' in string)");
  expectError(R"("x\uD83Dabc")", 1, 3, R"(unpaired surrogate '\uD83D' in string)");
  expectError(R"("\uD83D\u0041")", 1, 2, R"(unpaired surrogate '\uD83D' in string)");
  expectError(R"("\uDE00")", 1, 2, R"(unpaired surrogate '\uDE00' in string)");
  expectError(R"("\uD83D\u12")", 1, 8, R"(invalid \u escape (expected 4 hex digits))");
  expectError("\"a\xFF\"", 1, 3, "invalid UTF-8 in string");
  expectError("\"a\xC3\"", 1, 3, "invalid UTF-8 in string");
  expectError("\"\xC0\xAF\"", 1, 2, "invalid UTF-8 in string");      // overlong '/'
  expectError("\"\xED\xA0\x80\"", 1, 2, "invalid UTF-8 in string");  // encoded surrogate
}

TEST(Json, StructureErrors) {
  expectError("", 1, 1, "unexpected end of input");
  expectError("  // only a comment\n", 2, 1, "unexpected end of input");
  expectError("[1, 2", 1, 6, "unexpected end of input: '[' at 1:1 is never closed");
  expectError("{\n  \"a\": [1,\n", 3, 1, "unexpected end of input: '[' at 2:8 is never closed");
  expectError("{\"a\": ", 1, 7, "unexpected end of input: '{' at 1:1 is never closed");
  expectError("{\"a\": 1 \"b\": 2}", 1, 9, "expected ',' or '}' after object member");
  expectError("[1 2]", 1, 4, "expected ',' or ']' after array element");
  expectError("{\"a\" 1}", 1, 6, "expected ':' after object key");
  expectError("{1: 2}", 1, 2, "expected string key or '}'");
  expectError("{radius: 2}", 1, 2, "expected string key or '}' (keys must be in double quotes)");
  expectError("{'a': 2}", 1, 2, "expected string key or '}' (keys must be in double quotes)");
  expectError("{\"a\": 1, 2}", 1, 10, "expected string key after ','");
  expectError("[1, 2,]", 1, 6, "trailing comma before ']'");
  expectError("{\n  \"a\": 1,\n}", 2, 9, "trailing comma before '}'");
  expectError("[,1]", 1, 2, "expected a value, got ','");
  expectError("[1,,2]", 1, 4, "expected a value, got ','");
  expectError("{\"a\": }", 1, 7, "expected a value, got '}'");
  expectError("[1] [2]", 1, 5, "trailing characters after JSON value");
  expectError("{} // ok\n x", 2, 2, "trailing characters after JSON value");
  expectError("]", 1, 1, "expected a value, got ']'");
  expectError("[1, #]", 1, 5, "expected a value, got '#'");
  expectError("\xC2\xA0" "1", 1, 1, "expected a value, got U+00A0");
  expectError("[\x01]", 1, 2, "expected a value, got U+0001");
  expectError("\xFF", 1, 1, "expected a value, got byte 0xFF");
}

TEST(Json, Comments) {
  const Value v = parse("/* lead */ [1, // one\n 2 /* two */, /**/3]// end");
  ASSERT_EQ(v.items.size(), 3u);
  EXPECT_DOUBLE_EQ(v.items[2].number, 3.0);
  EXPECT_EQ(v.items[2].pos, (SourcePos{2, 19}));
  EXPECT_EQ(parse("/* a * / b ** */ 4").number, 4.0);
  // Comment markers inside strings are content.
  EXPECT_EQ(parse("\"// not /* a comment\"").string, "// not /* a comment");
  expectError("[1, /* never\n closed", 1, 5, "unterminated block comment");
  expectError("[1, / 2]", 1, 5, "unexpected character '/' (comments start with // or /*)");
  expectError("1 /", 1, 3, "unexpected character '/' (comments start with // or /*)");
}

TEST(Json, DuplicateKeys) {
  expectError("{\n  \"radius\": 1,\n  \"radius\": 2\n}", 3, 3,
              "duplicate key 'radius' (first at 2:3)");
  // The same key in different objects is fine.
  const Value v = parse("{\"a\": {\"x\": 1}, \"b\": {\"x\": 2}}");
  EXPECT_DOUBLE_EQ(v.find("b")->find("x")->number, 2.0);
  // Keys compare after unescaping.
  expectError(R"({"a": 1, "\u0061": 2})", 1, 10, "duplicate key 'a' (first at 1:2)");
}

TEST(Json, DepthLimit) {
  const auto nested = [](int depth) {
    return std::string(static_cast<std::size_t>(depth), '[') +
           std::string(static_cast<std::size_t>(depth), ']');
  };
  Value v = parse(nested(kMaxDepth));
  int depth = 0;
  for (const Value* p = &v; p->isArray(); p = p->items.empty() ? nullptr : &p->items[0]) {
    ++depth;
    if (p->items.empty()) break;
  }
  EXPECT_EQ(depth, kMaxDepth);
  expectError(nested(kMaxDepth + 1), 1, kMaxDepth + 1, "nesting too deep (maximum depth is 256)");
  std::string objects;
  for (int i = 0; i <= kMaxDepth; ++i) objects += "{\"k\":";
  expectError(objects, 1, 5 * kMaxDepth + 1, "nesting too deep (maximum depth is 256)");
  // Far deeper input must fail cleanly rather than overflow the stack.
  expectError(std::string(100000, '['), 1, kMaxDepth + 1,
              "nesting too deep (maximum depth is 256)");
}

TEST(Json, ByteOrderMark) {
  const Value v = parse("\xEF\xBB\xBF{\"a\": 1}");
  ASSERT_TRUE(v.isObject());
  // The BOM does not count as columns.
  EXPECT_EQ(v.pos, (SourcePos{1, 1}));
  EXPECT_EQ(v.members[0].keyPos, (SourcePos{1, 2}));
  expectError("\xEF\xBB\xBF", 1, 1, "unexpected end of input");
  expectError("\xEF\xBB\xBF" "[1,]", 1, 3, "trailing comma before ']'");
  // Only at the very start.
  expectError(" \xEF\xBB\xBF" "1", 1, 2, "expected a value, got U+FEFF");
}

TEST(Json, ValueIsCopyable) {
  const Value v = parse("{\"a\": [1, {\"b\": \"c\"}]}");
  Value copy = v;
  EXPECT_EQ(copy.find("a")->items[1].find("b")->string, "c");
  std::vector<Value> values(3, copy);
  EXPECT_EQ(values[2].members[0].key, "a");
}

}  // namespace
}  // namespace raymarch::json
