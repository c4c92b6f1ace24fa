#include "io/json.hpp"

#include <cassert>
#include <cmath>
#include <limits>

#include "io/file_io.hpp"
#include "io/number_text.hpp"

namespace ldst::io {
namespace {

constexpr std::string_view kUtf8Bom = "\xEF\xBB\xBF";
constexpr std::string_view kReplacementCharacter = "\xEF\xBF\xBD";  // U+FFFD
constexpr double kMaxExactInteger = 9007199254740992.0;             // 2^53

bool IsContinuationByte(unsigned char byte) { return (byte & 0xC0) == 0x80; }

/// Length of the well-formed UTF-8 sequence starting at text[pos] (1..4), or 0 when the bytes
/// there are not well-formed UTF-8 (overlong forms, surrogates and values past U+10FFFF too).
size_t Utf8SequenceLength(std::string_view text, size_t pos) {
  const auto byte = [&text](size_t i) { return static_cast<unsigned char>(text[i]); };
  const unsigned char lead = byte(pos);
  if (lead < 0x80) return 1;
  size_t length = 0;
  unsigned char second_min = 0x80;
  unsigned char second_max = 0xBF;
  if (lead >= 0xC2 && lead <= 0xDF) {
    length = 2;
  } else if (lead >= 0xE0 && lead <= 0xEF) {
    length = 3;
    if (lead == 0xE0) second_min = 0xA0;  // no overlong forms
    if (lead == 0xED) second_max = 0x9F;  // no surrogates
  } else if (lead >= 0xF0 && lead <= 0xF4) {
    length = 4;
    if (lead == 0xF0) second_min = 0x90;  // no overlong forms
    if (lead == 0xF4) second_max = 0x8F;  // nothing past U+10FFFF
  } else {
    return 0;
  }
  if (pos + length > text.size()) return 0;
  if (byte(pos + 1) < second_min || byte(pos + 1) > second_max) return 0;
  for (size_t i = 2; i < length; ++i) {
    if (!IsContinuationByte(byte(pos + i))) return 0;
  }
  return length;
}

void AppendUtf8(uint32_t code_point, std::string* out) {
  const auto put = [out](uint32_t bits) { *out += static_cast<char>(bits); };
  if (code_point < 0x80) {
    put(code_point);
  } else if (code_point < 0x800) {
    put(0xC0 | (code_point >> 6));
    put(0x80 | (code_point & 0x3F));
  } else if (code_point < 0x10000) {
    put(0xE0 | (code_point >> 12));
    put(0x80 | ((code_point >> 6) & 0x3F));
    put(0x80 | (code_point & 0x3F));
  } else {
    put(0xF0 | (code_point >> 18));
    put(0x80 | ((code_point >> 12) & 0x3F));
    put(0x80 | ((code_point >> 6) & 0x3F));
    put(0x80 | (code_point & 0x3F));
  }
}

int HexDigitValue(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

bool IsDigit(char c) { return c >= '0' && c <= '9'; }

/// "'x'" or "byte 0x1F" for error messages.
std::string DescribeChar(char c) {
  const auto byte = static_cast<unsigned char>(c);
  if (byte >= 0x20 && byte < 0x7F) return std::string("'") + c + "'";
  static constexpr char kHex[] = "0123456789ABCDEF";
  return std::string("byte 0x") + kHex[byte >> 4] + kHex[byte & 0xF];
}

/// Recursive-descent parser over the whole text. On failure it keeps the first error and its
/// byte offset; the public entry point turns the offset into line:column.
class Parser {
 public:
  explicit Parser(std::string_view text) : text_(text) {
    if (text_.substr(0, kUtf8Bom.size()) == kUtf8Bom) pos_ = kUtf8Bom.size();
  }

  Result<JsonValue> ParseDocument() {
    JsonValue value;
    SkipWhitespace();
    if (ParseValue(&value, 0)) {
      SkipWhitespace();
      if (!AtEnd()) Fail(pos_, "unexpected " + DescribeChar(text_[pos_]) + " after the value");
    }
    if (!error_.empty()) return InvalidArgument(PositionText(error_pos_) + ": " + error_);
    return value;
  }

 private:
  bool AtEnd() const { return pos_ >= text_.size(); }
  char Peek() const { return text_[pos_]; }

  bool Fail(size_t at, std::string message) {
    if (error_.empty()) {
      error_pos_ = at;
      error_ = std::move(message);
    }
    return false;
  }
  bool FailUnexpected(std::string_view expected) {
    if (AtEnd()) return Fail(pos_, "unexpected end of input, expected " + std::string(expected));
    return Fail(pos_, "unexpected " + DescribeChar(Peek()) + ", expected " + std::string(expected));
  }

  /// "line:column", both 1-based; columns count characters (UTF-8 sequences), not bytes.
  std::string PositionText(size_t offset) const {
    size_t line = 1;
    size_t column = 1;
    for (size_t i = 0; i < offset && i < text_.size(); ++i) {
      if (text_[i] == '\n') {
        ++line;
        column = 1;
      } else if (!IsContinuationByte(static_cast<unsigned char>(text_[i]))) {
        ++column;
      }
    }
    return std::to_string(line) + ":" + std::to_string(column);
  }

  void SkipWhitespace() {
    while (!AtEnd() && (Peek() == ' ' || Peek() == '\t' || Peek() == '\n' || Peek() == '\r')) {
      ++pos_;
    }
  }

  bool ParseValue(JsonValue* out, int depth) {
    if (AtEnd()) return FailUnexpected("a value");
    switch (Peek()) {
      case '{':
        return ParseObject(out, depth + 1);
      case '[':
        return ParseArray(out, depth + 1);
      case '"': {
        std::string text;
        if (!ParseString(&text)) return false;
        *out = JsonValue(std::move(text));
        return true;
      }
      case 't':
        return ParseLiteral("true", JsonValue(true), out);
      case 'f':
        return ParseLiteral("false", JsonValue(false), out);
      case 'n':
        return ParseLiteral("null", JsonValue(), out);
      default:
        if (Peek() == '-' || IsDigit(Peek())) return ParseNumber(out);
        return FailUnexpected("a value");
    }
  }

  bool ParseLiteral(std::string_view word, JsonValue value, JsonValue* out) {
    if (text_.substr(pos_, word.size()) != word) {
      return Fail(pos_, "invalid literal, expected '" + std::string(word) + "'");
    }
    pos_ += word.size();
    *out = std::move(value);
    return true;
  }

  bool CheckDepth(int depth) {
    if (depth <= kMaxJsonDepth) return true;
    return Fail(pos_, "nesting deeper than " + std::to_string(kMaxJsonDepth) + " levels");
  }

  bool ParseObject(JsonValue* out, int depth) {
    if (!CheckDepth(depth)) return false;
    ++pos_;  // '{'
    JsonValue::Object members;
    SkipWhitespace();
    if (!AtEnd() && Peek() == '}') {
      ++pos_;
      *out = JsonValue(std::move(members));
      return true;
    }
    while (true) {
      SkipWhitespace();
      if (AtEnd() || Peek() != '"') return FailUnexpected("a string key");
      const size_t key_pos = pos_;
      std::string key;
      if (!ParseString(&key)) return false;
      for (const JsonValue::Member& member : members) {
        if (member.first == key) return Fail(key_pos, "duplicate key \"" + key + "\"");
      }
      SkipWhitespace();
      if (AtEnd() || Peek() != ':') return FailUnexpected("':' after the object key");
      ++pos_;
      SkipWhitespace();
      JsonValue value;
      if (!ParseValue(&value, depth)) return false;
      members.emplace_back(std::move(key), std::move(value));
      SkipWhitespace();
      if (!AtEnd() && Peek() == ',') {
        ++pos_;
        continue;
      }
      if (!AtEnd() && Peek() == '}') {
        ++pos_;
        *out = JsonValue(std::move(members));
        return true;
      }
      return FailUnexpected("',' or '}' after an object member");
    }
  }

  bool ParseArray(JsonValue* out, int depth) {
    if (!CheckDepth(depth)) return false;
    ++pos_;  // '['
    JsonValue::Array items;
    SkipWhitespace();
    if (!AtEnd() && Peek() == ']') {
      ++pos_;
      *out = JsonValue(std::move(items));
      return true;
    }
    while (true) {
      SkipWhitespace();
      JsonValue item;
      if (!ParseValue(&item, depth)) return false;
      items.push_back(std::move(item));
      SkipWhitespace();
      if (!AtEnd() && Peek() == ',') {
        ++pos_;
        continue;
      }
      if (!AtEnd() && Peek() == ']') {
        ++pos_;
        *out = JsonValue(std::move(items));
        return true;
      }
      return FailUnexpected("',' or ']' after an array item");
    }
  }

  bool ScanDigits() {
    if (AtEnd() || !IsDigit(Peek())) return false;
    while (!AtEnd() && IsDigit(Peek())) ++pos_;
    return true;
  }

  bool ParseNumber(JsonValue* out) {
    const size_t start = pos_;
    if (Peek() == '-') ++pos_;
    if (!AtEnd() && Peek() == '0') {
      ++pos_;
      if (!AtEnd() && IsDigit(Peek())) return Fail(start, "leading zeros are not allowed");
    } else if (!ScanDigits()) {
      return FailUnexpected("a digit");
    }
    if (!AtEnd() && Peek() == '.') {
      ++pos_;
      if (!ScanDigits()) return FailUnexpected("a digit after the decimal point");
    }
    if (!AtEnd() && (Peek() == 'e' || Peek() == 'E')) {
      ++pos_;
      if (!AtEnd() && (Peek() == '+' || Peek() == '-')) ++pos_;
      if (!ScanDigits()) return FailUnexpected("a digit in the exponent");
    }
    const std::string_view text = text_.substr(start, pos_ - start);
    const ParsedNumber parsed = ParseDecimal(text);
    if (!parsed.value) {
      return Fail(start, "number " + std::string(text) + " is out of the double range");
    }
    *out = JsonValue(*parsed.value);
    return true;
  }

  /// Four hex digits at pos_ (after "\u"); -1 when malformed.
  int64_t ReadHex4() {
    if (pos_ + 4 > text_.size()) return -1;
    int64_t value = 0;
    for (size_t i = 0; i < 4; ++i) {
      const int digit = HexDigitValue(text_[pos_ + i]);
      if (digit < 0) return -1;
      value = value * 16 + digit;
    }
    pos_ += 4;
    return value;
  }

  /// Parses "\uXXXX" (pos_ at the 'u'), a surrogate pair when it is a high surrogate.
  bool ParseUnicodeEscape(size_t escape_pos, std::string* out) {
    ++pos_;  // 'u'
    const int64_t first = ReadHex4();
    if (first < 0) return Fail(escape_pos, "invalid \\u escape, expected 4 hex digits");
    uint32_t code_point = static_cast<uint32_t>(first);
    if (code_point >= 0xDC00 && code_point <= 0xDFFF) {
      return Fail(escape_pos, "lone low surrogate in \\u escape");
    }
    if (code_point >= 0xD800 && code_point <= 0xDBFF) {
      if (text_.substr(pos_, 2) != "\\u") {
        return Fail(escape_pos, "high surrogate not followed by a \\u low surrogate");
      }
      pos_ += 2;
      const int64_t second = ReadHex4();
      if (second < 0xDC00 || second > 0xDFFF) {
        return Fail(escape_pos, "high surrogate not followed by a \\u low surrogate");
      }
      code_point =
          0x10000 + ((code_point - 0xD800) << 10) + (static_cast<uint32_t>(second) - 0xDC00);
    }
    AppendUtf8(code_point, out);
    return true;
  }

  bool ParseEscape(std::string* out) {
    const size_t escape_pos = pos_;
    ++pos_;  // '\'
    if (AtEnd()) return Fail(escape_pos, "unterminated string");
    const char c = Peek();
    switch (c) {
      case '"':
        *out += '"';
        break;
      case '\\':
        *out += '\\';
        break;
      case '/':
        *out += '/';
        break;
      case 'b':
        *out += '\b';
        break;
      case 'f':
        *out += '\f';
        break;
      case 'n':
        *out += '\n';
        break;
      case 'r':
        *out += '\r';
        break;
      case 't':
        *out += '\t';
        break;
      case 'u':
        return ParseUnicodeEscape(escape_pos, out);
      default:
        return Fail(escape_pos, "invalid escape \\" + std::string(1, c));
    }
    ++pos_;
    return true;
  }

  /// Parses a string starting at its opening quote.
  bool ParseString(std::string* out) {
    const size_t start = pos_;
    ++pos_;  // '"'
    while (true) {
      if (AtEnd()) return Fail(start, "unterminated string");
      const char c = Peek();
      if (c == '"') {
        ++pos_;
        return true;
      }
      if (c == '\\') {
        if (!ParseEscape(out)) return false;
        continue;
      }
      if (static_cast<unsigned char>(c) < 0x20) {
        return Fail(pos_, "unescaped control character " + DescribeChar(c) + " in a string");
      }
      const size_t length = Utf8SequenceLength(text_, pos_);
      if (length == 0) return Fail(pos_, "invalid UTF-8 in a string");
      out->append(text_.substr(pos_, length));
      pos_ += length;
    }
  }

  std::string_view text_;
  size_t pos_ = 0;
  size_t error_pos_ = 0;
  std::string error_;
};

// ---- Writer ------------------------------------------------------------------------------------

void WriteString(std::string_view text, std::string* out) {
  static constexpr char kHex[] = "0123456789abcdef";
  *out += '"';
  size_t pos = 0;
  while (pos < text.size()) {
    const char c = text[pos];
    const auto byte = static_cast<unsigned char>(c);
    if (byte >= 0x80) {
      const size_t length = Utf8SequenceLength(text, pos);
      if (length == 0) {
        *out += kReplacementCharacter;  // keep the output valid UTF-8
        ++pos;
      } else {
        out->append(text.substr(pos, length));
        pos += length;
      }
      continue;
    }
    switch (c) {
      case '"':
        *out += "\\\"";
        break;
      case '\\':
        *out += "\\\\";
        break;
      case '\b':
        *out += "\\b";
        break;
      case '\f':
        *out += "\\f";
        break;
      case '\n':
        *out += "\\n";
        break;
      case '\r':
        *out += "\\r";
        break;
      case '\t':
        *out += "\\t";
        break;
      default:
        if (byte < 0x20) {
          *out += "\\u00";
          *out += kHex[byte >> 4];
          *out += kHex[byte & 0xF];
        } else {
          *out += c;
        }
    }
    ++pos;
  }
  *out += '"';
}

class Writer {
 public:
  explicit Writer(int indent) : indent_(indent > 0 ? static_cast<size_t>(indent) : 0) {}

  void Write(const JsonValue& value, size_t level) {
    switch (value.type()) {
      case JsonValue::Type::kNull:
        out_ += "null";
        break;
      case JsonValue::Type::kBool:
        out_ += value.AsBool() ? "true" : "false";
        break;
      case JsonValue::Type::kNumber:
        WriteNumber(value.AsNumber());
        break;
      case JsonValue::Type::kString:
        WriteString(value.AsString(), &out_);
        break;
      case JsonValue::Type::kArray:
        WriteArray(value.AsArray(), level);
        break;
      case JsonValue::Type::kObject:
        WriteObject(value.AsObject(), level);
        break;
    }
  }

  std::string Take() { return std::move(out_); }

 private:
  void WriteNumber(double number) {
    out_ += std::isfinite(number) ? FormatShortest(number) : "null";
  }

  void NewLine(size_t level) {
    if (indent_ == 0) return;
    out_ += '\n';
    out_.append(level * indent_, ' ');
  }

  void WriteArray(const JsonValue::Array& items, size_t level) {
    if (items.empty()) {
      out_ += "[]";
      return;
    }
    out_ += '[';
    for (size_t i = 0; i < items.size(); ++i) {
      if (i > 0) out_ += ',';
      NewLine(level + 1);
      Write(items[i], level + 1);
    }
    NewLine(level);
    out_ += ']';
  }

  void WriteObject(const JsonValue::Object& members, size_t level) {
    if (members.empty()) {
      out_ += "{}";
      return;
    }
    out_ += '{';
    for (size_t i = 0; i < members.size(); ++i) {
      if (i > 0) out_ += ',';
      NewLine(level + 1);
      WriteString(members[i].first, &out_);
      out_ += indent_ > 0 ? ": " : ":";
      Write(members[i].second, level + 1);
    }
    NewLine(level);
    out_ += '}';
  }

  size_t indent_;
  std::string out_;
};

std::string QuotedKey(std::string_view key) { return "\"" + std::string(key) + "\""; }

}  // namespace

// ---- JsonValue ---------------------------------------------------------------------------------

bool JsonValue::AsBool() const {
  assert(is_bool());
  const bool* value = std::get_if<bool>(&value_);
  return value != nullptr && *value;
}

double JsonValue::AsNumber() const {
  assert(is_number());
  const double* value = std::get_if<double>(&value_);
  return value != nullptr ? *value : std::numeric_limits<double>::quiet_NaN();
}

const std::string& JsonValue::AsString() const {
  assert(is_string());
  static const std::string kEmpty;
  const std::string* value = std::get_if<std::string>(&value_);
  return value != nullptr ? *value : kEmpty;
}

const JsonValue::Array& JsonValue::AsArray() const {
  assert(is_array());
  static const Array kEmpty;
  const Array* value = std::get_if<Array>(&value_);
  return value != nullptr ? *value : kEmpty;
}

const JsonValue::Object& JsonValue::AsObject() const {
  assert(is_object());
  static const Object kEmpty;
  const Object* value = std::get_if<Object>(&value_);
  return value != nullptr ? *value : kEmpty;
}

size_t JsonValue::size() const {
  if (const Array* items = std::get_if<Array>(&value_)) return items->size();
  if (const Object* members = std::get_if<Object>(&value_)) return members->size();
  return 0;
}

const JsonValue* JsonValue::Find(std::string_view key) const {
  const Object* members = std::get_if<Object>(&value_);
  if (members == nullptr) return nullptr;
  for (const Member& member : *members) {
    if (member.first == key) return &member.second;
  }
  return nullptr;
}

JsonValue* JsonValue::Find(std::string_view key) {
  return const_cast<JsonValue*>(static_cast<const JsonValue&>(*this).Find(key));
}

JsonValue& JsonValue::Set(std::string key, JsonValue value) {
  assert(is_null() || is_object());
  if (!is_object()) value_ = Object();
  if (JsonValue* existing = Find(key)) {
    *existing = std::move(value);
    return *existing;
  }
  Object& members = std::get<Object>(value_);
  members.emplace_back(std::move(key), std::move(value));
  return members.back().second;
}

JsonValue& JsonValue::Push(JsonValue item) {
  assert(is_null() || is_array());
  if (!is_array()) value_ = Array();
  Array& items = std::get<Array>(value_);
  items.push_back(std::move(item));
  return items.back();
}

const JsonValue& JsonValue::operator[](size_t index) const {
  assert(is_array() && index < size());
  return AsArray()[index];
}

const char* JsonValue::TypeName(Type type) {
  switch (type) {
    case Type::kNull:
      return "null";
    case Type::kBool:
      return "bool";
    case Type::kNumber:
      return "number";
    case Type::kString:
      return "string";
    case Type::kArray:
      return "array";
    case Type::kObject:
      return "object";
  }
  return "unknown";
}

Result<const JsonValue*> JsonValue::GetTyped(std::string_view key, Type type) const {
  if (!is_object()) {
    return InvalidArgument("cannot look up key " + QuotedKey(key) + " in a " +
                           TypeName(this->type()) + ", expected an object");
  }
  const JsonValue* member = Find(key);
  if (member == nullptr) return NotFound("missing key " + QuotedKey(key));
  if (member->type() != type) {
    return InvalidArgument("key " + QuotedKey(key) + ": expected a " + TypeName(type) + ", found " +
                           TypeName(member->type()));
  }
  return member;
}

Result<double> JsonValue::GetNumber(std::string_view key) const {
  Result<const JsonValue*> member = GetTyped(key, Type::kNumber);
  if (!member.ok()) return member.status();
  return (*member)->AsNumber();
}

Result<int64_t> JsonValue::GetInteger(std::string_view key) const {
  Result<double> number = GetNumber(key);
  if (!number.ok()) return number.status();
  if (std::trunc(*number) != *number || std::fabs(*number) > kMaxExactInteger) {
    return InvalidArgument("key " + QuotedKey(key) + ": expected an integer, found " +
                           FormatShortest(*number));
  }
  return static_cast<int64_t>(*number);
}

Result<bool> JsonValue::GetBool(std::string_view key) const {
  Result<const JsonValue*> member = GetTyped(key, Type::kBool);
  if (!member.ok()) return member.status();
  return (*member)->AsBool();
}

Result<std::string> JsonValue::GetString(std::string_view key) const {
  Result<const JsonValue*> member = GetTyped(key, Type::kString);
  if (!member.ok()) return member.status();
  return (*member)->AsString();
}

Result<const JsonValue*> JsonValue::GetArray(std::string_view key) const {
  return GetTyped(key, Type::kArray);
}

Result<const JsonValue*> JsonValue::GetObject(std::string_view key) const {
  return GetTyped(key, Type::kObject);
}

Result<double> JsonValue::GetNumberOr(std::string_view key, double fallback) const {
  const JsonValue* member = Find(key);
  if (is_object() && (member == nullptr || member->is_null())) return fallback;
  return GetNumber(key);
}

Result<std::string> JsonValue::GetStringOr(std::string_view key, std::string fallback) const {
  const JsonValue* member = Find(key);
  if (is_object() && (member == nullptr || member->is_null())) return fallback;
  return GetString(key);
}

// ---- Free functions ----------------------------------------------------------------------------

Result<JsonValue> ParseJson(std::string_view text) { return Parser(text).ParseDocument(); }

std::string WriteJson(const JsonValue& value, int indent) {
  Writer writer(indent);
  writer.Write(value, 0);
  return writer.Take();
}

Result<JsonValue> ReadJsonFile(const std::string& path) {
  // A config, scenario or report file; 64 MiB bounds what a wrong path (/dev/zero) can take.
  constexpr std::size_t kMaxJsonFileBytes = 64u << 20;
  Result<std::string> text = ReadTextFile(path, kMaxJsonFileBytes);
  if (!text.ok()) return text.status();
  Result<JsonValue> value = ParseJson(*text);
  if (!value.ok()) return Status(value.status().code(), path + ":" + value.status().message());
  return value;
}

Status WriteJsonFile(const std::string& path, const JsonValue& value) {
  return WriteTextFileAtomic(path, WriteJson(value) + "\n");
}

}  // namespace ldst::io
