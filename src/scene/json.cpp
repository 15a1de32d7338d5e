#include "scene/json.h"

#include <algorithm>
#include <charconv>
#include <cstdint>
#include <cstdio>
#include <unordered_map>
#include <utility>

namespace raymarch::json {

std::string toString(SourcePos pos) {
  return std::to_string(pos.line) + ":" + std::to_string(pos.column);
}

ParseError::ParseError(SourcePos p, std::string msg)
    : std::runtime_error(toString(p) + ": " + msg), pos(p), message(std::move(msg)) {}

const Value::Member* Value::findMember(std::string_view key) const {
  if (kind != Kind::Object) return nullptr;
  for (const Member& m : members) {
    if (m.key == key) return &m;
  }
  return nullptr;
}

const Value* Value::find(std::string_view key) const {
  const Member* m = findMember(key);
  return m ? &m->value : nullptr;
}

const char* Value::kindName(Kind k) {
  switch (k) {
    case Kind::Null: return "null";
    case Kind::Bool: return "boolean";
    case Kind::Number: return "number";
    case Kind::String: return "string";
    case Kind::Array: return "array";
    case Kind::Object: return "object";
  }
  return "unknown";
}

namespace {

bool isDigit(char c) { return c >= '0' && c <= '9'; }
bool isAlpha(char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z'); }
bool isWordChar(char c) { return isAlpha(c) || isDigit(c) || c == '_'; }

int hexValue(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

void appendUtf8(std::string& out, std::uint32_t cp) {
  if (cp < 0x80) {
    out += static_cast<char>(cp);
  } else if (cp < 0x800) {
    out += static_cast<char>(0xC0 | (cp >> 6));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  } else if (cp < 0x10000) {
    out += static_cast<char>(0xE0 | (cp >> 12));
    out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  } else {
    out += static_cast<char>(0xF0 | (cp >> 18));
    out += static_cast<char>(0x80 | ((cp >> 12) & 0x3F));
    out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  }
}

// Length of the well-formed UTF-8 sequence at s[0], or 0 if it is malformed (this rejects
// overlong forms, encoded surrogates and code points above U+10FFFF, per RFC 3629).
std::size_t utf8SequenceLength(std::string_view s, std::uint32_t* codePoint = nullptr) {
  const auto byte = [&](std::size_t i) { return static_cast<unsigned char>(s[i]); };
  const unsigned char b0 = byte(0);
  std::size_t len = 0;
  std::uint32_t cp = 0;
  std::uint32_t min = 0;
  if (b0 < 0x80) {
    len = 1, cp = b0;
  } else if ((b0 & 0xE0) == 0xC0) {
    len = 2, cp = b0 & 0x1F, min = 0x80;
  } else if ((b0 & 0xF0) == 0xE0) {
    len = 3, cp = b0 & 0x0F, min = 0x800;
  } else if ((b0 & 0xF8) == 0xF0) {
    len = 4, cp = b0 & 0x07, min = 0x10000;
  } else {
    return 0;
  }
  if (s.size() < len) return 0;
  for (std::size_t i = 1; i < len; ++i) {
    if ((byte(i) & 0xC0) != 0x80) return 0;
    cp = (cp << 6) | (byte(i) & 0x3F);
  }
  if (cp < min || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return 0;
  if (codePoint) *codePoint = cp;
  return len;
}

// How a character at the start of `s` is shown in messages: 'x', U+00A0 or byte 0xFF.
std::string describeChar(std::string_view s) {
  const unsigned char c = static_cast<unsigned char>(s[0]);
  if (c >= 0x20 && c < 0x7F) return std::string("'") + s[0] + "'";
  std::uint32_t cp = c;
  char buf[16];
  if (c >= 0x80 && utf8SequenceLength(s, &cp) == 0) {
    std::snprintf(buf, sizeof buf, "byte 0x%02X", static_cast<unsigned>(c));
  } else {
    std::snprintf(buf, sizeof buf, "U+%04X", static_cast<unsigned>(cp));
  }
  return buf;
}

class Parser {
 public:
  explicit Parser(std::string_view text) : text_(text) {}

  Value parseDocument() {
    // Editors on Windows like to prepend a BOM; it is not part of the JSON text.
    if (text_.substr(0, 3) == "\xEF\xBB\xBF") pos_ = lineStart_ = 3;
    skipWhitespace();
    if (atEnd()) fail(here(), "unexpected end of input");
    Value root = parseValue();
    skipWhitespace();
    if (!atEnd()) fail(here(), "trailing characters after JSON value");
    return root;
  }

 private:
  struct OpenContainer {
    char bracket;
    SourcePos pos;
  };

  std::string_view text_;
  std::size_t pos_ = 0;
  int line_ = 1;
  std::size_t lineStart_ = 0;
  std::vector<OpenContainer> open_;  // innermost last; its size is the nesting depth

  bool atEnd() const { return pos_ >= text_.size(); }
  char peek() const { return text_[pos_]; }
  SourcePos here() const { return {line_, static_cast<int>(pos_ - lineStart_) + 1}; }

  [[noreturn]] static void fail(SourcePos pos, std::string message) {
    throw ParseError(pos, std::move(message));
  }

  // At end of input, naming the innermost unclosed container is the most useful hint.
  [[noreturn]] void failEndOfInput() const {
    std::string message = "unexpected end of input";
    if (!open_.empty()) {
      const OpenContainer& c = open_.back();
      message += std::string(": '") + c.bracket + "' at " + toString(c.pos) + " is never closed";
    }
    fail(here(), message);
  }

  void newline() {
    ++line_;
    lineStart_ = pos_ + 1;
  }

  void skipWhitespace() {
    while (!atEnd()) {
      const char c = peek();
      if (c == ' ' || c == '\t' || c == '\r') {
        ++pos_;
      } else if (c == '\n') {
        newline();
        ++pos_;
      } else if (c == '/') {
        skipComment();
      } else {
        return;
      }
    }
  }

  void skipComment() {
    const SourcePos start = here();
    const char next = pos_ + 1 < text_.size() ? text_[pos_ + 1] : '\0';
    if (next == '/') {
      // The '\n' itself is left to skipWhitespace so line counting stays in one place.
      while (!atEnd() && peek() != '\n') ++pos_;
    } else if (next == '*') {
      pos_ += 2;
      while (true) {
        if (atEnd()) fail(start, "unterminated block comment");
        if (peek() == '*' && pos_ + 1 < text_.size() && text_[pos_ + 1] == '/') {
          pos_ += 2;
          return;
        }
        if (peek() == '\n') newline();
        ++pos_;
      }
    } else {
      fail(start, "unexpected character '/' (comments start with // or /*)");
    }
  }

  void enter(char bracket) {
    if (static_cast<int>(open_.size()) >= kMaxDepth) {
      fail(here(), "nesting too deep (maximum depth is " + std::to_string(kMaxDepth) + ")");
    }
    open_.push_back({bracket, here()});
    ++pos_;
  }

  Value parseValue() {
    skipWhitespace();
    if (atEnd()) failEndOfInput();
    const char c = peek();
    if (c == '{') return parseObject();
    if (c == '[') return parseArray();
    if (c == '"') {
      Value v;
      v.kind = Value::Kind::String;
      v.pos = here();
      v.string = parseString();
      return v;
    }
    if (c == '-' || isDigit(c)) return parseNumber();
    if (isAlpha(c)) return parseLiteral();
    fail(here(), "expected a value, got " + describeChar(text_.substr(pos_)));
  }

  Value parseArray() {
    Value v;
    v.kind = Value::Kind::Array;
    v.pos = here();
    enter('[');
    skipWhitespace();
    if (!atEnd() && peek() == ']') {
      ++pos_;
      open_.pop_back();
      return v;
    }
    while (true) {
      v.items.push_back(parseValue());
      skipWhitespace();
      if (atEnd()) failEndOfInput();
      if (peek() == ']') break;
      if (peek() != ',') fail(here(), "expected ',' or ']' after array element");
      const SourcePos comma = here();
      ++pos_;
      skipWhitespace();
      if (!atEnd() && peek() == ']') fail(comma, "trailing comma before ']'");
    }
    ++pos_;
    open_.pop_back();
    return v;
  }

  Value parseObject() {
    Value v;
    v.kind = Value::Kind::Object;
    v.pos = here();
    enter('{');
    skipWhitespace();
    if (!atEnd() && peek() == '}') {
      ++pos_;
      open_.pop_back();
      return v;
    }
    std::unordered_map<std::string, SourcePos> seen;  // key -> first position, for duplicates
    bool afterComma = false;
    while (true) {
      skipWhitespace();
      if (atEnd()) failEndOfInput();
      if (peek() != '"') {
        std::string message = afterComma ? "expected string key after ','"
                                         : "expected string key or '}'";
        // Unquoted and single-quoted keys are the usual JavaScript habits.
        if (isAlpha(peek()) || peek() == '_' || peek() == '\'') {
          message += " (keys must be in double quotes)";
        }
        fail(here(), message);
      }
      Value::Member member;
      member.keyPos = here();
      member.key = parseString();
      if (auto [it, inserted] = seen.emplace(member.key, member.keyPos); !inserted) {
        fail(member.keyPos,
             "duplicate key '" + member.key + "' (first at " + toString(it->second) + ")");
      }
      skipWhitespace();
      if (atEnd()) failEndOfInput();
      if (peek() != ':') fail(here(), "expected ':' after object key");
      ++pos_;
      member.value = parseValue();
      v.members.push_back(std::move(member));
      skipWhitespace();
      if (atEnd()) failEndOfInput();
      if (peek() == '}') break;
      if (peek() != ',') fail(here(), "expected ',' or '}' after object member");
      const SourcePos comma = here();
      ++pos_;
      skipWhitespace();
      if (!atEnd() && peek() == '}') fail(comma, "trailing comma before '}'");
      afterComma = true;
    }
    ++pos_;
    open_.pop_back();
    return v;
  }

  // Reads four hex digits at pos_ (already past "\u"); -1 if they are not there.
  int readHex4() {
    if (text_.size() - pos_ < 4) return -1;
    int value = 0;
    for (int i = 0; i < 4; ++i) {
      const int h = hexValue(text_[pos_ + i]);
      if (h < 0) return -1;
      value = value * 16 + h;
    }
    pos_ += 4;
    return value;
  }

  std::string parseString() {
    const SourcePos start = here();
    ++pos_;  // opening quote
    std::string out;
    while (true) {
      if (atEnd()) fail(start, "unterminated string");
      const char c = peek();
      const auto u = static_cast<unsigned char>(c);
      if (c == '"') {
        ++pos_;
        return out;
      }
      if (c == '\\') {
        parseEscape(out, start);
      } else if (c == '\n' || c == '\r') {
        // A raw line break almost always means the closing quote was forgotten.
        fail(start, "unterminated string");
      } else if (u < 0x20) {
        fail(here(), "control character in string");
      } else if (u < 0x80) {
        out += c;
        ++pos_;
      } else {
        const std::size_t len = utf8SequenceLength(text_.substr(pos_));
        if (len == 0) fail(here(), "invalid UTF-8 in string");
        out.append(text_.substr(pos_, len));
        pos_ += len;
      }
    }
  }

  void parseEscape(std::string& out, SourcePos stringStart) {
    const SourcePos escape = here();
    ++pos_;  // backslash
    if (atEnd()) fail(stringStart, "unterminated string");
    const char c = peek();
    ++pos_;
    switch (c) {
      case '"': out += '"'; return;
      case '\\': out += '\\'; return;
      case '/': out += '/'; return;
      case 'b': out += '\b'; return;
      case 'f': out += '\f'; return;
      case 'n': out += '\n'; return;
      case 'r': out += '\r'; return;
      case 't': out += '\t'; return;
      case 'u': break;
      default: {
        const std::string shown = static_cast<unsigned char>(c) >= 0x20 && c != 0x7F
                                      ? "'\\" + std::string(1, c) + "'"
                                      : describeChar(text_.substr(pos_ - 1));
        fail(escape, "invalid escape " + shown + " in string");
      }
    }
    const int unit = readHex4();
    if (unit < 0) fail(escape, "invalid \\u escape (expected 4 hex digits)");
    const auto unpaired = [&](int value) {
      char buf[48];
      std::snprintf(buf, sizeof buf, "unpaired surrogate '\\u%04X' in string", value);
      fail(escape, buf);
    };
    if (unit >= 0xDC00 && unit <= 0xDFFF) unpaired(unit);
    std::uint32_t cp = static_cast<std::uint32_t>(unit);
    if (unit >= 0xD800 && unit <= 0xDBFF) {
      // UTF-16 needs a low surrogate right after a high one to form one code point.
      if (text_.substr(pos_, 2) != "\\u") unpaired(unit);
      const SourcePos lowEscape = here();
      pos_ += 2;
      const int low = readHex4();
      if (low < 0) fail(lowEscape, "invalid \\u escape (expected 4 hex digits)");
      if (low < 0xDC00 || low > 0xDFFF) unpaired(unit);
      cp = 0x10000 + ((static_cast<std::uint32_t>(unit) - 0xD800) << 10) +
           (static_cast<std::uint32_t>(low) - 0xDC00);
    }
    appendUtf8(out, cp);
  }

  Value parseNumber() {
    Value v;
    v.kind = Value::Kind::Number;
    v.pos = here();
    const std::size_t begin = pos_;
    // Match the RFC 8259 grammar by hand, since from_chars accepts forms JSON forbids.
    bool ok = true;
    std::size_t p = pos_;
    const auto digitsFrom = [&](std::size_t q) {
      while (q < text_.size() && isDigit(text_[q])) ++q;
      return q;
    };
    if (p < text_.size() && text_[p] == '-') ++p;
    if (p < text_.size() && text_[p] == '0') {
      ++p;
    } else if (p < text_.size() && isDigit(text_[p])) {
      p = digitsFrom(p);
    } else {
      ok = false;
    }
    if (ok && p < text_.size() && text_[p] == '.') {
      const std::size_t q = digitsFrom(p + 1);
      ok = q > p + 1;
      p = q;
    }
    if (ok && p < text_.size() && (text_[p] == 'e' || text_[p] == 'E')) {
      ++p;
      if (p < text_.size() && (text_[p] == '+' || text_[p] == '-')) ++p;
      const std::size_t q = digitsFrom(p);
      ok = q > p;
      p = q;
    }
    // "01", "1.5x" or "1." are one bad token to the reader, so report them whole.
    if (ok && p < text_.size() && (isWordChar(text_[p]) || text_[p] == '.')) ok = false;
    if (!ok) {
      std::size_t end = p;
      while (end < text_.size() &&
             (isWordChar(text_[end]) || text_[end] == '.' || text_[end] == '+' ||
              text_[end] == '-')) {
        ++end;
      }
      if (end == begin) end = begin + 1;
      fail(v.pos, "invalid number '" + std::string(text_.substr(begin, end - begin)) + "'");
    }
    const char* first = text_.data() + begin;
    const char* last = text_.data() + p;
    const auto result = std::from_chars(first, last, v.number);
    if (result.ec == std::errc::result_out_of_range) {
      if (!isUnderflow(std::string_view(first, static_cast<std::size_t>(last - first)))) {
        fail(v.pos, "number out of range '" + std::string(first, last) + "'");
      }
      // Too small for a double: round to zero like strtod does, keeping the sign.
      v.number = *first == '-' ? -0.0 : 0.0;
    } else if (result.ec != std::errc() || result.ptr != last) {
      fail(v.pos, "invalid number '" + std::string(first, last) + "'");
    }
    pos_ = p;
    return v;
  }

  // For an out-of-range but well-formed number: is it tiny rather than huge?
  static bool isUnderflow(std::string_view number) {
    std::size_t i = number[0] == '-' ? 1 : 0;
    long intDigits = 0;
    long fracDigits = 0;
    long firstInt = -1;   // index of the leading nonzero digit among the integer digits
    long firstFrac = -1;  // ... or among the fraction digits
    bool inFraction = false;
    for (; i < number.size() && number[i] != 'e' && number[i] != 'E'; ++i) {
      const char d = number[i];
      if (d == '.') {
        inFraction = true;
      } else if (!inFraction) {
        if (firstInt < 0 && d != '0') firstInt = intDigits;
        ++intDigits;
      } else {
        if (firstInt < 0 && firstFrac < 0 && d != '0') firstFrac = fracDigits;
        ++fracDigits;
      }
    }
    long magnitude = 0;  // decimal exponent of the leading nonzero digit, before the 'e' part
    if (firstInt >= 0) {
      magnitude = intDigits - 1 - firstInt;
    } else if (firstFrac >= 0) {
      magnitude = -(firstFrac + 1);
    } else {
      return true;
    }
    long exponent = 0;
    if (i < number.size()) {
      std::string_view digits = number.substr(i + 1);
      const bool negative = !digits.empty() && digits[0] == '-';
      if (!digits.empty() && (digits[0] == '-' || digits[0] == '+')) digits.remove_prefix(1);
      for (char d : digits) {
        exponent = std::min(exponent * 10 + (d - '0'), 100000000L);  // saturate: only sign matters
      }
      if (negative) exponent = -exponent;
    }
    return magnitude + exponent < 0;
  }

  Value parseLiteral() {
    Value v;
    v.pos = here();
    std::size_t end = pos_;
    while (end < text_.size() && isWordChar(text_[end])) ++end;
    const std::string_view word = text_.substr(pos_, end - pos_);
    if (word == "true" || word == "false") {
      v.kind = Value::Kind::Bool;
      v.boolean = word == "true";
    } else if (word == "null") {
      v.kind = Value::Kind::Null;
    } else {
      std::string message = "invalid literal '" + std::string(word) + "'";
      std::string lower(word);
      for (char& ch : lower) ch = (ch >= 'A' && ch <= 'Z') ? static_cast<char>(ch + 32) : ch;
      if (lower == "true" || lower == "false" || lower == "null") {
        message += " (did you mean '" + lower + "'?)";
      } else if (lower == "nan" || lower == "infinity" || lower == "inf") {
        message += " (JSON has no NaN or Infinity)";
      } else {
        message += " (strings must be in double quotes)";
      }
      fail(v.pos, message);
    }
    pos_ = end;
    return v;
  }
};

}  // namespace

Value parse(std::string_view text) { return Parser(text).parseDocument(); }

}  // namespace raymarch::json
