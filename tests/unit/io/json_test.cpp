#include "io/json.hpp"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "temp_dir.hpp"

namespace ldst::io {
namespace {

JsonValue MustParse(std::string_view text) {
  Result<JsonValue> value = ParseJson(text);
  EXPECT_TRUE(value.ok()) << value.status().ToString();
  return value.ok() ? std::move(value).value() : JsonValue();
}

/// The parse error message for `text` ("" when it parses).
std::string ParseError(std::string_view text) {
  Result<JsonValue> value = ParseJson(text);
  if (value.ok()) return "";
  EXPECT_EQ(value.status().code(), StatusCode::kInvalidArgument);
  return value.status().message();
}

uint64_t Bits(double value) {
  uint64_t bits = 0;
  std::memcpy(&bits, &value, sizeof(bits));
  return bits;
}

JsonValue SampleDocument() {
  JsonValue root;
  root.Set("version", 2);
  root.Set("name", "cal \"A\"\n\ttab");
  root.Set("valid", true);
  root.Set("nothing", nullptr);
  JsonValue trackers;
  for (int i = 0; i < 2; ++i) {
    JsonValue tracker;
    tracker.Set("tracker_id", "T" + std::to_string(i + 1));
    tracker.Set("lever_arm_m", JsonValue::Array{0.1, -0.25, 1e-300});
    tracker.Set("empty_array", JsonValue::Array{});
    tracker.Set("empty_object", JsonValue::Object{});
    trackers.Push(std::move(tracker));
  }
  root.Set("trackers", std::move(trackers));
  root.Set("nested", JsonValue::Array{JsonValue::Array{1, JsonValue::Array{2, "x"}}, false});
  return root;
}

TEST(JsonParseTest, ParsesScalars) {
  EXPECT_TRUE(MustParse("null").is_null());
  EXPECT_TRUE(MustParse(" true ").AsBool());
  EXPECT_FALSE(MustParse("false").AsBool());
  EXPECT_EQ(MustParse("-12.5e1").AsNumber(), -125.0);
  EXPECT_EQ(MustParse("\"hi\"").AsString(), "hi");
  EXPECT_EQ(MustParse("0").AsNumber(), 0.0);
  EXPECT_EQ(MustParse("1E+2").AsNumber(), 100.0);
}

TEST(JsonParseTest, KeepsObjectMembersInFileOrder) {
  const JsonValue value = MustParse(R"({"z": 1, "a": {"y": [1, 2, {"k": null}]}, "m": "s"})");
  ASSERT_TRUE(value.is_object());
  ASSERT_EQ(value.size(), 3u);
  EXPECT_EQ(value.AsObject()[0].first, "z");
  EXPECT_EQ(value.AsObject()[1].first, "a");
  EXPECT_EQ(value.AsObject()[2].first, "m");
  const JsonValue* y = value.Find("a")->Find("y");
  ASSERT_NE(y, nullptr);
  ASSERT_EQ(y->size(), 3u);
  EXPECT_EQ((*y)[1].AsNumber(), 2.0);
  EXPECT_TRUE((*y)[2].Find("k")->is_null());
  EXPECT_EQ(value.Find("missing"), nullptr);
}

TEST(JsonRoundTripTest, NestedValuesSurviveWriteThenParse) {
  const JsonValue document = SampleDocument();
  const std::string text = WriteJson(document);
  EXPECT_EQ(MustParse(text), document) << text;
  EXPECT_EQ(MustParse(WriteJson(document, 0)), document);
  EXPECT_EQ(WriteJson(MustParse(text)), text);  // stable
}

TEST(JsonWriteTest, PrettyPrintsWithTwoSpaces) {
  JsonValue value;
  value.Set("a", 1);
  value.Set("b", JsonValue::Array{true, nullptr});
  value.Set("c", JsonValue::Object{});
  value.Set("d", JsonValue::Array{});
  EXPECT_EQ(WriteJson(value),
            "{\n"
            "  \"a\": 1,\n"
            "  \"b\": [\n"
            "    true,\n"
            "    null\n"
            "  ],\n"
            "  \"c\": {},\n"
            "  \"d\": []\n"
            "}");
  EXPECT_EQ(WriteJson(value, 0), R"({"a":1,"b":[true,null],"c":{},"d":[]})");
  EXPECT_EQ(WriteJson(JsonValue(3.5)), "3.5");
}

TEST(JsonWriteTest, NumbersRoundTripExactly) {
  const double samples[] = {0.1,
                            0.30000000000000004,
                            1e-300,
                            5e-324,
                            std::numeric_limits<double>::max(),
                            std::numeric_limits<double>::min(),
                            -123456.789,
                            9007199254740993.0,
                            1e21,
                            123.0};
  for (const double sample : samples) {
    const std::string text = WriteJson(JsonValue(sample));
    EXPECT_EQ(Bits(MustParse(text).AsNumber()), Bits(sample)) << text;
  }
  EXPECT_EQ(WriteJson(JsonValue(0.1)), "0.1");
  EXPECT_EQ(WriteJson(JsonValue(1e-300)), "1e-300");
  EXPECT_EQ(WriteJson(JsonValue(123.0)), "123");

  std::mt19937_64 rng(1);
  for (int i = 0; i < 5000; ++i) {
    const uint64_t bits = rng();
    double value = 0.0;
    std::memcpy(&value, &bits, sizeof(value));
    if (!std::isfinite(value)) continue;
    const std::string text = WriteJson(JsonValue(value));
    ASSERT_EQ(Bits(MustParse(text).AsNumber()), bits) << text;
  }
}

TEST(JsonWriteTest, NegativeZeroIsWrittenAsMinusZeroAndKeepsItsSign) {
  EXPECT_EQ(WriteJson(JsonValue(-0.0)), "-0");
  const double parsed = MustParse("-0").AsNumber();
  EXPECT_EQ(parsed, 0.0);
  EXPECT_TRUE(std::signbit(parsed));
  EXPECT_EQ(WriteJson(MustParse("-0.0")), "-0");
}

TEST(JsonWriteTest, NonFiniteNumbersAreWrittenAsNull) {
  const JsonValue value = JsonValue::Array{std::numeric_limits<double>::quiet_NaN(),
                                           std::numeric_limits<double>::infinity(),
                                           -std::numeric_limits<double>::infinity()};
  EXPECT_EQ(WriteJson(value, 0), "[null,null,null]");
}

TEST(JsonWriteTest, EscapesQuotesBackslashesAndControlCharacters) {
  EXPECT_EQ(WriteJson(JsonValue(std::string("a\"b\\c/\b\f\n\r\t\x01\x1f", 13))),
            R"("a\"b\\c/\b\f\n\r\t\u0001\u001f")");
  EXPECT_EQ(WriteJson(JsonValue("\xC3\xA9")), "\"\xC3\xA9\"");        // UTF-8 written as is
  EXPECT_EQ(WriteJson(JsonValue("bad\xFF")), "\"bad\xEF\xBF\xBD\"");  // invalid -> U+FFFD
}

TEST(JsonParseTest, DecodesUnicodeEscapesIncludingSurrogatePairs) {
  EXPECT_EQ(MustParse(R"("\u0041\u00e9\u20AC")").AsString(), "A\xC3\xA9\xE2\x82\xAC");
  EXPECT_EQ(MustParse(R"("\ud83d\ude00")").AsString(), "\xF0\x9F\x98\x80");  // U+1F600
  EXPECT_EQ(MustParse(R"("\u0000")").AsString(), std::string(1, '\0'));
  EXPECT_EQ(MustParse(R"("\"\\\/\b\f\n\r\t")").AsString(), "\"\\/\b\f\n\r\t");
  EXPECT_EQ(MustParse("\"\xF0\x9F\x98\x80 raw\"").AsString(), "\xF0\x9F\x98\x80 raw");
  // Round trip of the decoded text.
  const JsonValue smiley = MustParse(R"("\ud83d\ude00\u0007")");
  EXPECT_EQ(MustParse(WriteJson(smiley)), smiley);
}

TEST(JsonParseTest, RejectsBadUnicode) {
  EXPECT_EQ(ParseError(R"("\ud83d")"), "1:2: high surrogate not followed by a \\u low surrogate");
  EXPECT_EQ(ParseError(R"("\ud83dx")"), "1:2: high surrogate not followed by a \\u low surrogate");
  EXPECT_EQ(ParseError(R"("\ud83d\u0041")"),
            "1:2: high surrogate not followed by a \\u low surrogate");
  EXPECT_EQ(ParseError(R"("\ude00")"), "1:2: lone low surrogate in \\u escape");
  EXPECT_EQ(ParseError(R"("\u12g4")"), "1:2: invalid \\u escape, expected 4 hex digits");
  EXPECT_EQ(ParseError("\"\xFF\""), "1:2: invalid UTF-8 in a string");
  EXPECT_EQ(ParseError("\"\xC0\xAF\""), "1:2: invalid UTF-8 in a string");      // overlong
  EXPECT_EQ(ParseError("\"\xED\xA0\x80\""), "1:2: invalid UTF-8 in a string");  // surrogate
  EXPECT_EQ(ParseError("\"\xE2\x82\""), "1:2: invalid UTF-8 in a string");      // truncated
}

TEST(JsonParseTest, ErrorsGiveLineAndColumn) {
  EXPECT_EQ(ParseError("{\n  \"a\": 1,\n  \"b\" 2\n}"),
            "3:7: unexpected '2', expected ':' after the object key");
  EXPECT_EQ(ParseError("[1, 2"),
            "1:6: unexpected end of input, expected ',' or ']' after an array item");
  EXPECT_EQ(ParseError("[1,]"), "1:4: unexpected ']', expected a value");
  EXPECT_EQ(ParseError("{\"a\":1,}"), "1:8: unexpected '}', expected a string key");
  EXPECT_EQ(ParseError("{\"a\":1 \"b\":2}"),
            "1:8: unexpected '\"', expected ',' or '}' after an object member");
  EXPECT_EQ(ParseError(""), "1:1: unexpected end of input, expected a value");
  EXPECT_EQ(ParseError("   \n  "), "2:3: unexpected end of input, expected a value");
  EXPECT_EQ(ParseError("tru"), "1:1: invalid literal, expected 'true'");
  EXPECT_EQ(ParseError("nul"), "1:1: invalid literal, expected 'null'");
  EXPECT_EQ(ParseError("'a'"), "1:1: unexpected ''', expected a value");
  EXPECT_EQ(ParseError("\"abc"), "1:1: unterminated string");
  EXPECT_EQ(ParseError("\"a\nb\""), "1:3: unescaped control character byte 0x0A in a string");
  EXPECT_EQ(ParseError(R"("\x")"), "1:2: invalid escape \\x");
  EXPECT_EQ(ParseError(R"({"a": 1, "a": 2})"), "1:10: duplicate key \"a\"");
  // Columns count characters, not bytes: "é" is one column.
  EXPECT_EQ(ParseError("[\"\xC3\xA9\", x]"), "1:7: unexpected 'x', expected a value");
}

TEST(JsonParseTest, RejectsMalformedNumbers) {
  EXPECT_EQ(ParseError("01"), "1:1: leading zeros are not allowed");
  EXPECT_EQ(ParseError("-"), "1:2: unexpected end of input, expected a digit");
  EXPECT_EQ(ParseError("1."),
            "1:3: unexpected end of input, expected a digit after the decimal point");
  EXPECT_EQ(ParseError("1e+"), "1:4: unexpected end of input, expected a digit in the exponent");
  EXPECT_EQ(ParseError(".5"), "1:1: unexpected '.', expected a value");
  EXPECT_EQ(ParseError("+1"), "1:1: unexpected '+', expected a value");
  EXPECT_EQ(ParseError("1e400"), "1:1: number 1e400 is out of the double range");
  EXPECT_EQ(ParseError("NaN"), "1:1: unexpected 'N', expected a value");
  EXPECT_EQ(MustParse("1e-400").AsNumber(), 0.0);  // underflow -> 0
}

TEST(JsonParseTest, RejectsTrailingGarbage) {
  EXPECT_EQ(ParseError("{} x"), "1:4: unexpected 'x' after the value");
  EXPECT_EQ(ParseError("1 2"), "1:3: unexpected '2' after the value");
  EXPECT_EQ(ParseError("[]]"), "1:3: unexpected ']' after the value");
  EXPECT_EQ(ParseError("null\n\x01"), "2:1: unexpected byte 0x01 after the value");
  EXPECT_TRUE(ParseJson(" {} \n\t\r\n").ok());
  EXPECT_TRUE(ParseJson("\xEF\xBB\xBF{}").ok());  // byte order mark
}

TEST(JsonParseTest, RejectsNestingDeeperThanTheLimit) {
  const auto nested = [](int depth) {
    return std::string(static_cast<size_t>(depth), '[') +
           std::string(static_cast<size_t>(depth), ']');
  };
  EXPECT_TRUE(ParseJson(nested(kMaxJsonDepth)).ok());
  EXPECT_EQ(ParseError(nested(kMaxJsonDepth + 1)), "1:257: nesting deeper than 256 levels");
  std::string objects;
  for (int i = 0; i <= kMaxJsonDepth; ++i) objects += "{\"a\":";
  objects += "1";
  for (int i = 0; i <= kMaxJsonDepth; ++i) objects += "}";
  EXPECT_NE(ParseError(objects).find("nesting deeper than 256 levels"), std::string::npos);
  // Far deeper input fails fast instead of overflowing the stack.
  EXPECT_FALSE(ParseJson(std::string(100000, '[')).ok());
}

TEST(JsonValueTest, CheckedAccessors) {
  const JsonValue value =
      MustParse(R"({"n": 2.5, "i": 42, "s": "x", "b": true, "a": [1], "o": {}, "z": null})");
  EXPECT_EQ(*value.GetNumber("n"), 2.5);
  EXPECT_EQ(*value.GetInteger("i"), 42);
  EXPECT_EQ(*value.GetString("s"), "x");
  EXPECT_EQ(*value.GetBool("b"), true);
  EXPECT_EQ((*value.GetArray("a"))->size(), 1u);
  EXPECT_TRUE((*value.GetObject("o"))->is_object());
  EXPECT_EQ(*value.GetNumberOr("missing", 7.0), 7.0);
  EXPECT_EQ(*value.GetNumberOr("z", 7.0), 7.0);
  EXPECT_EQ(*value.GetNumberOr("n", 7.0), 2.5);
  EXPECT_EQ(*value.GetStringOr("missing", "d"), "d");

  Result<double> missing = value.GetNumber("range_m");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.status().code(), StatusCode::kNotFound);
  EXPECT_EQ(missing.status().message(), "missing key \"range_m\"");

  Result<double> wrong = value.GetNumber("s");
  ASSERT_FALSE(wrong.ok());
  EXPECT_EQ(wrong.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(wrong.status().message(), "key \"s\": expected a number, found string");
  EXPECT_FALSE(value.GetNumberOr("s", 1.0).ok());

  Result<int64_t> fraction = value.GetInteger("n");
  ASSERT_FALSE(fraction.ok());
  EXPECT_EQ(fraction.status().message(), "key \"n\": expected an integer, found 2.5");

  Result<double> not_object = JsonValue(1.0).GetNumber("x");
  ASSERT_FALSE(not_object.ok());
  EXPECT_EQ(not_object.status().code(), StatusCode::kInvalidArgument);
}

TEST(JsonValueTest, SetReplacesInPlaceAndPushAppends) {
  JsonValue value;
  value.Set("a", 1);
  value.Set("b", 2);
  value.Set("a", "again");
  ASSERT_EQ(value.size(), 2u);
  EXPECT_EQ(value.AsObject()[0].first, "a");
  EXPECT_EQ(value.AsObject()[0].second.AsString(), "again");
  JsonValue array;
  array.Push(1);
  array.Push(JsonValue::Array{}).Push(2);  // Push returns the new item
  ASSERT_EQ(array.size(), 2u);
  EXPECT_EQ(array[0].AsNumber(), 1.0);
  ASSERT_TRUE(array[1].is_array());
  EXPECT_EQ(array[1][0].AsNumber(), 2.0);
}

TEST(JsonValueTest, ConstructorsPickTheRightType) {
  EXPECT_TRUE(JsonValue(3).is_number());
  EXPECT_TRUE(JsonValue(size_t{3}).is_number());
  EXPECT_TRUE(JsonValue(2.5f).is_number());
  EXPECT_TRUE(JsonValue(true).is_bool());
  EXPECT_TRUE(JsonValue("text").is_string());
  EXPECT_TRUE(JsonValue(std::string_view("text")).is_string());
  EXPECT_TRUE(JsonValue(nullptr).is_null());
  EXPECT_TRUE(JsonValue().is_null());
}

TEST(JsonFileTest, WriteThenReadFile) {
  testing::TempDir dir;
  const std::string path = dir.File("cal.json");
  const JsonValue document = SampleDocument();
  ASSERT_TRUE(WriteJsonFile(path, document).ok());
  Result<JsonValue> read = ReadJsonFile(path);
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  EXPECT_EQ(*read, document);
}

TEST(JsonFileTest, ErrorsNameThePath) {
  testing::TempDir dir;
  const std::string path = dir.Write("bad.json", "{\n  \"a\": tru\n}\n");
  Result<JsonValue> read = ReadJsonFile(path);
  ASSERT_FALSE(read.ok());
  EXPECT_EQ(read.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(read.status().message(), path + ":2:8: invalid literal, expected 'true'");

  Result<JsonValue> missing = ReadJsonFile(dir.File("missing.json"));
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.status().code(), StatusCode::kNotFound);
}

// A config member naming a scenario file (ldst-ingest's "scenario") may point anywhere; an
// endless file is an error that names it, not a process that fills the memory.
TEST(JsonFileTest, AnEndlessFileIsAnErrorNamingThePath) {
  Result<JsonValue> read = ReadJsonFile("/dev/zero");
  ASSERT_FALSE(read.ok());
  EXPECT_EQ(read.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(read.status().message(), "/dev/zero: larger than 67108864 bytes");
}

}  // namespace
}  // namespace ldst::io
