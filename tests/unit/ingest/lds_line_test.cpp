// The LDS line protocol: accepted forms, the reference tag, and every malformed shape (counted,
// never a zero range); the framer over chunks split anywhere.
#include "lds_line.hpp"

#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace ldst::ingest {
namespace {

LdsReading Ok(const std::string& line) {
  const LdsParseOutcome o = ParseLdsLine(line);
  EXPECT_EQ(o.kind, LdsLineKind::kReading) << line << ": " << o.error;
  return o.reading.value_or(LdsReading{});
}

std::string Error(const std::string& line) {
  const LdsParseOutcome o = ParseLdsLine(line);
  EXPECT_EQ(o.kind, LdsLineKind::kMalformed) << line;
  EXPECT_FALSE(o.reading.has_value()) << line;
  return o.error;
}

TEST(LdsLine, RangeOnly) {
  const LdsReading r = Ok("123.456");
  EXPECT_DOUBLE_EQ(r.range_m, 123.456);
  EXPECT_FALSE(r.signal_strength.has_value());
  EXPECT_TRUE(r.reference_id.empty());
  EXPECT_DOUBLE_EQ(Ok("1.5e2\r\n").range_m, 150.0);
  EXPECT_DOUBLE_EQ(Ok("  42.0\t").range_m, 42.0);
}

TEST(LdsLine, RangeAndSignalStrength) {
  const LdsReading r = Ok("123.456,87");
  EXPECT_DOUBLE_EQ(r.range_m, 123.456);
  ASSERT_TRUE(r.signal_strength.has_value());
  EXPECT_DOUBLE_EQ(*r.signal_strength, 87.0);
  EXPECT_DOUBLE_EQ(*Ok("10 , -3.5").signal_strength, -3.5);
}

TEST(LdsLine, ReferenceTagMarksAReferenceSighting) {
  LdsReading r = Ok("123.456,87,ref=R1");
  EXPECT_EQ(r.reference_id, "R1");
  EXPECT_DOUBLE_EQ(*r.signal_strength, 87.0);
  r = Ok("123.456,,ref=church:spire-2");
  EXPECT_EQ(r.reference_id, "church:spire-2");
  EXPECT_FALSE(r.signal_strength.has_value());
  r = Ok("99.5,ref=R_2.a");
  EXPECT_EQ(r.reference_id, "R_2.a");
  EXPECT_DOUBLE_EQ(r.range_m, 99.5);
  EXPECT_EQ(Ok("1,2,ref=" + std::string(63, 'x')).reference_id.size(), 63u);
}

TEST(LdsLine, CommonTargetTagMarksACommonTargetSighting) {
  LdsReading r = Ok("412.8,90,tgt=mast-3");
  EXPECT_EQ(r.target_id, "mast-3");
  EXPECT_TRUE(r.reference_id.empty());
  EXPECT_EQ(r.signal_strength, 90.0);
  r = Ok("99.5,tgt=T_2.a");
  EXPECT_EQ(r.target_id, "T_2.a");
  EXPECT_FALSE(r.signal_strength.has_value());
  EXPECT_TRUE(Ok("123.456,87").target_id.empty());
  EXPECT_NE(Error("12.5,87,tgt=").find("empty target_id"), std::string::npos);
  EXPECT_NE(Error("12.5,87,tgt=a b").find("target_id"), std::string::npos);
  EXPECT_NE(Error("12.5,87,tgt=" + std::string(64, 'x')).find("at most 63"), std::string::npos);
  EXPECT_NE(Error("12.5,87,tag=x").find("tgt=<target_id>"), std::string::npos);
  EXPECT_NE(Error("12.5,tgt=x,87").find("last field"), std::string::npos);
}

TEST(LdsLine, EmptyAndCommentLinesAreIgnored) {
  for (const char* line : {"", "   ", "\r\n", "# LDS started", "  # note"}) {
    const LdsParseOutcome o = ParseLdsLine(line);
    EXPECT_EQ(o.kind, LdsLineKind::kIgnored) << "'" << line << "'";
    EXPECT_FALSE(o.reading.has_value());
  }
}

TEST(LdsLine, MalformedLinesNameTheProblemAndNeverGiveARange) {
  EXPECT_NE(Error("12,5x").find("field 2 (signal_strength)"), std::string::npos);
  EXPECT_NE(Error("abc").find("field 1 (range_m): 'abc' is not a number"), std::string::npos);
  EXPECT_NE(Error("0").find("not > 0"), std::string::npos);
  EXPECT_NE(Error("0.000").find("not > 0"), std::string::npos);
  EXPECT_NE(Error("-5.2").find("not > 0"), std::string::npos);
  EXPECT_NE(Error("nan").find("not a finite number"), std::string::npos);
  EXPECT_NE(Error("inf,3").find("not a finite number"), std::string::npos);
  EXPECT_NE(Error(",87").find("field 1 (range_m): is empty"), std::string::npos);
  EXPECT_NE(Error("E255").find("field 1"), std::string::npos);  // device error code
  EXPECT_NE(Error("12.5,").find("field 2"), std::string::npos);
  EXPECT_NE(Error("12.5,87,R1").find("ref="), std::string::npos);
  EXPECT_NE(Error("12.5,87,ref=").find("empty reference_id"), std::string::npos);
  EXPECT_NE(Error("12.5,87,ref=R 1").find("character outside"), std::string::npos);
  EXPECT_NE(Error("12.5,87,ref=" + std::string(64, 'x')).find("at most 63"), std::string::npos);
  EXPECT_NE(Error("12.5,ref=R1,87").find("last field"), std::string::npos);
  EXPECT_NE(Error("1,2,3,4").find("4 fields"), std::string::npos);
  EXPECT_NE(Error("12.5 m").find("not a number"), std::string::npos);
  EXPECT_NE(Error(std::string(300, '1')).find("longer than 256"), std::string::npos);
}

TEST(LdsLineFramer, ChunksSplitAnywhereGiveTheSameLines) {
  const std::string stream = "10.5,80\r\n20.25\n\nbad\r30,1,ref=R1\n# c\n40";
  for (std::size_t step = 1; step <= stream.size(); ++step) {
    SCOPED_TRACE(step);
    LdsLineFramer framer;
    std::vector<double> ranges;
    std::vector<std::string> malformed;
    int ignored = 0;
    auto on_line = [&](std::string_view line, const LdsParseOutcome& o) {
      if (o.kind == LdsLineKind::kReading) ranges.push_back(o.reading->range_m);
      if (o.kind == LdsLineKind::kMalformed) malformed.emplace_back(line);
      if (o.kind == LdsLineKind::kIgnored) ++ignored;
    };
    for (std::size_t i = 0; i < stream.size(); i += step) {
      framer.Feed(std::string_view(stream).substr(i, step), false, on_line);
    }
    framer.Finish(on_line);
    EXPECT_EQ(ranges, (std::vector<double>{10.5, 20.25, 30.0, 40.0}));
    EXPECT_EQ(malformed, (std::vector<std::string>{"bad"}));
    EXPECT_EQ(ignored, 1);  // the comment; the empty line between CR/LF runs is not reported
  }
}

TEST(LdsLineFramer, DatagramEndsALineAndLongLinesAreReportedOnce) {
  LdsLineFramer framer;
  std::vector<double> ranges;
  int malformed = 0;
  auto on_line = [&](std::string_view, const LdsParseOutcome& o) {
    if (o.kind == LdsLineKind::kReading) ranges.push_back(o.reading->range_m);
    if (o.kind == LdsLineKind::kMalformed) ++malformed;
  };
  framer.Feed("12.5", true, on_line);
  framer.Feed("13.5", true, on_line);
  EXPECT_EQ(ranges, (std::vector<double>{12.5, 13.5}));
  framer.Feed(std::string(1000, '7'), false, on_line);
  framer.Feed(std::string(1000, '7') + "\n14.5\n", false, on_line);
  EXPECT_EQ(malformed, 1);
  EXPECT_EQ(ranges.back(), 14.5);
}

TEST(LdsLine, PrintableExcerptEscapesBinary) {
  EXPECT_EQ(PrintableExcerpt(std::string("a\x01\xff", 3)), "a\\x01\\xFF");
  EXPECT_EQ(PrintableExcerpt(std::string(10, 'z'), 4), "zzzz...");
}

}  // namespace
}  // namespace ldst::ingest
