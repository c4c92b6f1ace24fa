#include "io/csv.hpp"

#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "temp_dir.hpp"

namespace ldst::io {
namespace {

CsvReader MustParse(std::string_view text) {
  Result<CsvReader> reader = CsvReader::Parse(text);
  EXPECT_TRUE(reader.ok()) << reader.status().ToString();
  return std::move(reader).value();
}

TEST(CsvReaderTest, ReadsHeaderAndRowsWithLineNumbers) {
  const CsvReader reader = MustParse("a,b\n1,x\n2,y\n");
  EXPECT_EQ(reader.columns(), (std::vector<std::string>{"a", "b"}));
  ASSERT_EQ(reader.rows().size(), 2u);
  EXPECT_EQ(reader.rows()[0].line(), 2u);
  EXPECT_EQ(reader.rows()[1].line(), 3u);
  EXPECT_EQ(*reader.rows()[1].GetString("b"), "y");
  EXPECT_EQ(*reader.rows()[1].GetDouble("a"), 2.0);
  EXPECT_TRUE(reader.rows()[0].status().ok());
}

TEST(CsvReaderTest, ColumnsAreLookedUpByNameAndUnknownOnesIgnored) {
  const CsvReader reader = MustParse("extra,b,a\nzzz,x,1\n");
  EXPECT_TRUE(reader.RequireColumns({"a", "b"}).ok());
  EXPECT_EQ(*reader.rows()[0].GetDouble("a"), 1.0);
  EXPECT_EQ(*reader.rows()[0].GetString("b"), "x");
}

TEST(CsvReaderTest, HeaderNamesAreTrimmed) {
  const CsvReader reader = MustParse(" a ,\tb\n1,2\n");
  EXPECT_TRUE(reader.HasColumn("a"));
  EXPECT_TRUE(reader.HasColumn("b"));
}

TEST(CsvReaderTest, QuotedFieldsKeepCommasQuotesAndLineBreaks) {
  const CsvReader reader =
      MustParse("id,note\n\"T,1\",\"say \"\"hi\"\"\"\n\"T2\",\"two\nlines\"\nT3,plain\n");
  ASSERT_EQ(reader.rows().size(), 3u);
  EXPECT_EQ(*reader.rows()[0].GetString("id"), "T,1");
  EXPECT_EQ(*reader.rows()[0].GetString("note"), "say \"hi\"");
  EXPECT_EQ(*reader.rows()[1].GetString("note"), "two\nlines");
  EXPECT_EQ(reader.rows()[1].line(), 3u);
  EXPECT_EQ(reader.rows()[2].line(), 5u);  // the quoted line break counts
  EXPECT_EQ(*reader.rows()[2].GetString("id"), "T3");
}

TEST(CsvReaderTest, ToleratesCrlfBlankLinesAndBom) {
  const CsvReader reader = MustParse(
      "\xEF\xBB\xBF"
      "a,b\r\n1,2\r\n\r\n\n3,4\r\n");
  EXPECT_EQ(reader.columns(), (std::vector<std::string>{"a", "b"}));
  ASSERT_EQ(reader.rows().size(), 2u);
  EXPECT_EQ(*reader.rows()[0].GetString("b"), "2");  // no stray '\r'
  EXPECT_EQ(reader.rows()[1].line(), 5u);
  EXPECT_EQ(*reader.rows()[1].GetDouble("b"), 4.0);
}

TEST(CsvReaderTest, LastLineWithoutNewlineAndEmptyTrailingField) {
  const CsvReader reader = MustParse("a,b\n1,");
  ASSERT_EQ(reader.rows().size(), 1u);
  EXPECT_TRUE(reader.rows()[0].status().ok());
  EXPECT_EQ(*reader.rows()[0].GetString("b"), "");
}

TEST(CsvReaderTest, CommaAtTheEndOfTheTextReadsNothingBeyondIt) {
  // The view ends after the ','; the byte after it (a quote) is not part of the text. Found by
  // tests/fuzz (corpus/*_csv/regress-trailing-comma): the splitter read text_[size()].
  const std::string buffer = "a,b\n1,\"";
  Result<CsvReader> reader =
      CsvReader::Parse(std::string_view(buffer).substr(0, buffer.size() - 1));
  ASSERT_TRUE(reader.ok()) << reader.status().ToString();
  ASSERT_EQ(reader->rows().size(), 1u);
  EXPECT_TRUE(reader->rows()[0].status().ok());
  EXPECT_EQ(*reader->rows()[0].GetString("b"), "");
}

TEST(CsvReaderTest, HeaderErrorsFailTheWholeRead) {
  Result<CsvReader> duplicate = CsvReader::Parse("a,b,a\n1,2,3\n", "obs.csv");
  ASSERT_FALSE(duplicate.ok());
  EXPECT_EQ(duplicate.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(duplicate.status().message(),
            "obs.csv: line 1: duplicate column name \"a\" in the header (columns 1 and 3)");

  Result<CsvReader> unnamed = CsvReader::Parse("a,,b\n");
  ASSERT_FALSE(unnamed.ok());
  EXPECT_NE(unnamed.status().message().find("header column 2 has no name"), std::string::npos);

  Result<CsvReader> empty = CsvReader::Parse("\n\n");
  ASSERT_FALSE(empty.ok());
  EXPECT_NE(empty.status().message().find("empty file"), std::string::npos);
}

TEST(CsvReaderTest, UnterminatedQuoteFailsTheWholeRead) {
  Result<CsvReader> reader = CsvReader::Parse("a,b\n1,2\n3,\"open\n4,5\n", "f.csv");
  ASSERT_FALSE(reader.ok());
  EXPECT_EQ(reader.status().message(), "f.csv: line 3: unterminated quoted field");
}

TEST(CsvReaderTest, MalformedRecordsCarryAStatusAndDoNotStopTheRead) {
  const CsvReader reader = MustParse("a,b\n1\n\"x\"y,2\nab\"c,3\n1,2,3\n5,6\n");
  ASSERT_EQ(reader.rows().size(), 5u);
  EXPECT_EQ(reader.rows()[0].status().message(),
            "line 2: 1 field(s), but the header has 2 columns");
  EXPECT_EQ(reader.rows()[1].status().message(), "line 3: text after the closing quote of field 1");
  EXPECT_EQ(reader.rows()[2].status().message(), "line 4: a quote inside unquoted field 1");
  EXPECT_EQ(reader.rows()[3].status().message(),
            "line 5: 3 field(s), but the header has 2 columns");
  EXPECT_TRUE(reader.rows()[4].status().ok());
  EXPECT_EQ(reader.rows()[4].line(), 6u);

  Result<std::string> missing = reader.rows()[0].GetString("b");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.status().message(),
            "line 2, column b: missing field (the record has 1 field(s))");
}

TEST(CsvRecordTest, NumberErrorsNameLineColumnAndText) {
  const CsvReader reader = MustParse("range_m,x\n1,0\n2,0\nabc,0\n,0\n1e999,0\n");
  Result<double> bad = reader.rows()[2].GetDouble("range_m");
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(bad.status().message(), "line 4, column range_m: \"abc\" is not a number");

  Result<double> empty = reader.rows()[3].GetDouble("range_m");
  ASSERT_FALSE(empty.ok());
  EXPECT_EQ(empty.status().message(), "line 5, column range_m: empty field, expected a number");

  Result<double> huge = reader.rows()[4].GetDouble("range_m");
  ASSERT_FALSE(huge.ok());
  EXPECT_EQ(huge.status().message(), "line 6, column range_m: \"1e999\" is out of range");

  Result<double> unknown = reader.rows()[0].GetDouble("nope");
  ASSERT_FALSE(unknown.ok());
  EXPECT_EQ(unknown.status().message(), "line 2, column nope: no such column in the header");
}

TEST(CsvRecordTest, LongOrControlTextIsShortenedInMessages) {
  const CsvReader reader = MustParse("v\n\"" + std::string(60, 'x') + "\"\n\"a\tb\"\n");
  EXPECT_EQ(reader.rows()[0].GetDouble("v").status().message(),
            "line 2, column v: \"" + std::string(40, 'x') + "...\" is not a number");
  EXPECT_EQ(reader.rows()[1].GetDouble("v").status().message(),
            "line 3, column v: \"a?b\" is not a number");
}

TEST(CsvRecordTest, NonFiniteNumbersRejectedUnlessAllowed) {
  const CsvReader reader = MustParse("v\nnan\ninf\n-Infinity\n");
  for (const CsvRecord& row : reader.rows()) {
    Result<double> rejected = row.GetDouble("v");
    ASSERT_FALSE(rejected.ok());
    EXPECT_NE(rejected.status().message().find("is not a finite number"), std::string::npos)
        << rejected.status().message();
    Result<double> allowed = row.GetDouble("v", NonFinite::kAllow);
    ASSERT_TRUE(allowed.ok());
    EXPECT_FALSE(std::isfinite(*allowed));
  }
  EXPECT_EQ(reader.rows()[0].GetDouble("v").status().message(),
            "line 2, column v: \"nan\" is not a finite number");
}

TEST(CsvRecordTest, NumbersMayHaveSurroundingBlanks) {
  const CsvReader reader = MustParse("v\n 1.25 \n");
  EXPECT_EQ(*reader.rows()[0].GetDouble("v"), 1.25);
}

TEST(CsvRecordTest, OptionalGettersTreatAbsentColumnsAndEmptyFieldsAsUnset) {
  const CsvReader reader = MustParse("a,s\n,\n2,x\nbad,y\n");
  EXPECT_FALSE(reader.rows()[0].GetOptionalDouble("a")->has_value());
  EXPECT_FALSE(reader.rows()[0].GetOptionalString("s")->has_value());
  EXPECT_FALSE(reader.rows()[0].GetOptionalDouble("absent")->has_value());
  EXPECT_FALSE(reader.rows()[0].GetOptionalString("absent")->has_value());
  EXPECT_EQ(reader.rows()[1].GetOptionalDouble("a")->value(), 2.0);
  EXPECT_EQ(reader.rows()[1].GetOptionalString("s")->value(), "x");
  EXPECT_FALSE(reader.rows()[2].GetOptionalDouble("a").ok());
}

TEST(CsvReaderTest, RequireColumnsNamesEveryMissingColumn) {
  Result<CsvReader> reader = CsvReader::Parse("a,b\n", "obs.csv");
  ASSERT_TRUE(reader.ok());
  const Status status = reader->RequireColumns({"a", "range_m", "b", "lat_deg"});
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(status.message(), "obs.csv: missing required column(s): range_m, lat_deg");
}

TEST(CsvWriterTest, QuotesOnlyWhenNeeded) {
  CsvWriter writer({"id", "note", "v"});
  writer.Add("T1").Add("plain").Add(0.1);
  ASSERT_TRUE(writer.EndRow().ok());
  writer.Add("T,2").Add("say \"hi\"\nbye").AddFixed(2.0, 3);
  ASSERT_TRUE(writer.EndRow().ok());
  EXPECT_EQ(writer.text(), "id,note,v\nT1,plain,0.1\n\"T,2\",\"say \"\"hi\"\"\nbye\",2.000\n");
}

TEST(CsvWriterTest, WrongFieldCountIsAnErrorAndTheRowIsDropped) {
  CsvWriter writer({"a", "b"});
  writer.Add("1");
  EXPECT_EQ(writer.EndRow().code(), StatusCode::kInvalidArgument);
  writer.Add("1").Add("2");
  EXPECT_TRUE(writer.EndRow().ok());
  EXPECT_EQ(writer.text(), "a,b\n1,2\n");
}

TEST(CsvWriterTest, SingleColumnEmptyFieldStaysARow) {
  CsvWriter writer({"a"});
  writer.Add("");
  ASSERT_TRUE(writer.EndRow().ok());
  const CsvReader reader = MustParse(writer.text());
  ASSERT_EQ(reader.rows().size(), 1u);
  EXPECT_EQ(*reader.rows()[0].GetString("a"), "");
}

TEST(CsvRoundTripTest, TrickyTextAndExactDoublesSurviveWriteThenRead) {
  const std::vector<std::string> texts = {
      "", "plain", "a,b", "\"", "x\"\"y", "line\nbreak", "cr\r\nlf", " padded ", "ünïcødé"};
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> uniform(-1e7, 1e7);
  std::vector<double> numbers = {0.1, 1e-300, -0.0, 5e-324, std::numeric_limits<double>::max()};
  for (int i = 0; i < 200; ++i) numbers.push_back(uniform(rng));

  CsvWriter writer({"text", "number"});
  for (size_t i = 0; i < numbers.size(); ++i) {
    writer.Add(texts[i % texts.size()]).Add(numbers[i]);
    ASSERT_TRUE(writer.EndRow().ok());
  }
  testing::TempDir dir;
  const std::string path = dir.File("round_trip.csv");
  ASSERT_TRUE(writer.WriteFile(path).ok());
  Result<CsvReader> reader = CsvReader::ReadFile(path);
  ASSERT_TRUE(reader.ok()) << reader.status().ToString();
  ASSERT_EQ(reader->rows().size(), numbers.size());
  for (size_t i = 0; i < numbers.size(); ++i) {
    const CsvRecord& row = reader->rows()[i];
    EXPECT_EQ(*row.GetString("text"), texts[i % texts.size()]) << i;
    const double number = *row.GetDouble("number");
    EXPECT_EQ(number, numbers[i]) << i;
    EXPECT_EQ(std::signbit(number), std::signbit(numbers[i])) << i;
  }
}

TEST(CsvReaderTest, MissingFileIsNotFound) {
  testing::TempDir dir;
  Result<CsvReader> reader = CsvReader::ReadFile(dir.File("nope.csv"));
  ASSERT_FALSE(reader.ok());
  EXPECT_EQ(reader.status().code(), StatusCode::kNotFound);
  EXPECT_NE(reader.status().message().find("nope.csv"), std::string::npos);
}

TEST(CsvReaderTest, DirectoryIsAnIoError) {
  testing::TempDir dir;
  Result<CsvReader> reader = CsvReader::ReadFile(dir.path().string());
  ASSERT_FALSE(reader.ok());
  EXPECT_EQ(reader.status().code(), StatusCode::kIoError);
}

TEST(CsvWriterTest, WriteIntoMissingDirectoryIsAnIoError) {
  testing::TempDir dir;
  CsvWriter writer({"a"});
  const Status status = writer.WriteFile(dir.File("no/such/dir/x.csv"));
  EXPECT_EQ(status.code(), StatusCode::kIoError);
}

}  // namespace
}  // namespace ldst::io
