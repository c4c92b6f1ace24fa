// Rangefinder sentences (TruPulse $PLTIT, LaserAce $PTNLA): the HV layout in metres, feet and
// yards, checksums present, absent and wrong, missing fields, other message types and every
// malformed shape; the sample streams of tests/data/rangefinder; the pointing check's bound,
// azimuth wrap and declination.
#include "rangefinder_sentence.hpp"

#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "geodesy/geodesy.hpp"
#include "line_framer.hpp"
#include "nmea_test_util.hpp"
#include "pointing_check.hpp"

namespace ldst::ingest {
namespace {

using nmea::testing::WithChecksum;
constexpr RangefinderFormat kTru = RangefinderFormat::kPltit;
constexpr RangefinderFormat kAce = RangefinderFormat::kPtnla;

RangefinderReading Ok(RangefinderFormat format, const std::string& line) {
  const RangefinderOutcome o = ParseRangefinderSentence(format, line);
  EXPECT_EQ(o.kind, RangefinderKind::kReading) << line << ": " << o.error;
  return o.reading.value_or(RangefinderReading{});
}

RangefinderOutcome Not(RangefinderFormat format, const std::string& line, RangefinderKind kind) {
  const RangefinderOutcome o = ParseRangefinderSentence(format, line);
  EXPECT_EQ(o.kind, kind) << line << ": " << o.error;
  EXPECT_FALSE(o.reading.has_value()) << line;
  return o;
}

TEST(RangefinderSentence, TruPulseHvInMetresKeepsEveryField) {
  const RangefinderReading r = Ok(kTru, "$PLTIT,HV,149.99,M,40.5,D,-0.3,D,150.00,M*70\r\n");
  EXPECT_DOUBLE_EQ(r.slope_distance_m, 150.0);
  EXPECT_DOUBLE_EQ(*r.horizontal_distance_m, 149.99);
  EXPECT_DOUBLE_EQ(*r.azimuth_deg, 40.5);
  EXPECT_DOUBLE_EQ(*r.inclination_deg, -0.3);
  EXPECT_TRUE(r.has_pointing());
}

TEST(RangefinderSentence, LaserAceHvHasTheSameLayoutAndLowerCaseChecksums) {
  const RangefinderReading r = Ok(kAce, "$PTNLA,HV,166.24,Y,40.2,D,-0.4,D,166.25,Y*6b");
  EXPECT_DOUBLE_EQ(r.slope_distance_m, 166.25 * 0.9144);
  EXPECT_DOUBLE_EQ(*r.horizontal_distance_m, 166.24 * 0.9144);
  EXPECT_DOUBLE_EQ(*r.inclination_deg, -0.4);
}

TEST(RangefinderSentence, FeetAndYardsUseTheExactInternationalFactors) {
  EXPECT_DOUBLE_EQ(Ok(kTru, WithChecksum("PLTIT,HV,,,10,D,0,D,500.00,F")).slope_distance_m, 152.4);
  EXPECT_DOUBLE_EQ(Ok(kTru, WithChecksum("PLTIT,HV,,,10,D,0,D,1,F")).slope_distance_m, 0.3048);
  EXPECT_DOUBLE_EQ(Ok(kTru, WithChecksum("PLTIT,HV,,,10,D,0,D,1,Y")).slope_distance_m, 0.9144);
  EXPECT_DOUBLE_EQ(Ok(kAce, WithChecksum("PTNLA,HV,,,10,D,0,D,1000,Y")).slope_distance_m, 914.4);
  EXPECT_DOUBLE_EQ(Ok(kAce, WithChecksum("PTNLA,HV,,,10,D,0,D,12.5,M")).slope_distance_m, 12.5);
}

TEST(RangefinderSentence, ChecksumHonouredWhenPresentOptionalWhenAbsent) {
  EXPECT_DOUBLE_EQ(Ok(kTru, "$PLTIT,HV,154.00,M,40.1,D,-0.3,D,154.00,M").slope_distance_m, 154.0);
  const RangefinderOutcome wrong =
      Not(kTru, "$PLTIT,HV,151.00,M,40.0,D,-0.3,D,151.00,M*7C", RangefinderKind::kChecksum);
  EXPECT_NE(wrong.error.find("'7C' does not match the sentence's 7D"), std::string::npos)
      << wrong.error;
  Not(kTru, "$PLTIT,HV,151.00,M,40.0,D,-0.3,D,151.00,M*7", RangefinderKind::kChecksum);
  Not(kTru, "$PLTIT,HV,151.00,M,40.0,D,-0.3,D,151.00,M*7DD", RangefinderKind::kChecksum);
  Not(kTru, "$PLTIT,HV,151.00,M,40.0,D,-0.3,D,151.00,M*ZZ", RangefinderKind::kChecksum);
  Not(kTru, "$PLTIT,HV,151.00,M,40.0,D,-0.3,D,151.00,M*", RangefinderKind::kChecksum);
  // A changed digit under an unchanged checksum.
  Not(kTru, "$PLTIT,HV,149.99,M,40.5,D,-0.3,D,150.01,M*70", RangefinderKind::kChecksum);
}

TEST(RangefinderSentence, NoSlopeDistanceIsNoRange) {
  const RangefinderOutcome o =
      Not(kTru, WithChecksum("PLTIT,HV,150.00,M,40.0,D,-0.3,D,,"), RangefinderKind::kNoRange);
  EXPECT_NE(o.error.find("slope_distance"), std::string::npos) << o.error;
  Not(kAce, WithChecksum("PTNLA,HV,150.00,M,40.0,D,-0.3,D,,M"), RangefinderKind::kNoRange);
}

TEST(RangefinderSentence, MissingAzimuthOrInclinationKeepsTheRangeWithoutPointing) {
  const RangefinderReading a = Ok(kTru, WithChecksum("PLTIT,HV,,,,,-0.3,D,153.50,M"));
  EXPECT_DOUBLE_EQ(a.slope_distance_m, 153.5);
  EXPECT_FALSE(a.azimuth_deg.has_value());
  EXPECT_FALSE(a.horizontal_distance_m.has_value());
  EXPECT_FALSE(a.has_pointing());
  const RangefinderReading i = Ok(kAce, WithChecksum("PTNLA,HV,153.4,M,12.0,D,,D,153.50,M"));
  EXPECT_DOUBLE_EQ(*i.azimuth_deg, 12.0);
  EXPECT_FALSE(i.inclination_deg.has_value());
  EXPECT_FALSE(i.has_pointing());
}

TEST(RangefinderSentence, OtherMessageTypesAreIgnoredWithTheirName) {
  const RangefinderOutcome ht =
      Not(kTru, WithChecksum("PLTIT,HT,12.3,M"), RangefinderKind::kOtherMessage);
  EXPECT_EQ(ht.message, "HT");
  EXPECT_EQ(
      Not(kTru, WithChecksum("PLTIT,ML,1.0,M,2.0,D,3.0,D,4.0,M"), RangefinderKind::kOtherMessage)
          .message,
      "ML");
  Not(kAce, WithChecksum("PTNLA,HT,12.3,M"), RangefinderKind::kOtherMessage);
  // A bad checksum is a checksum error whatever the message.
  Not(kTru, "$PLTIT,HT,12.3,M*00", RangefinderKind::kChecksum);
  Not(kTru, "", RangefinderKind::kIgnored);
  Not(kTru, "  \t", RangefinderKind::kIgnored);
}

TEST(RangefinderSentence, MalformedShapesNameTheField) {
  struct Case {
    RangefinderFormat format;
    std::string line;
    std::string says;
  };
  const std::vector<Case> cases = {
      {kTru, WithChecksum("PTNLA,HV,,,10,D,0,D,1,M"), "'PTNLA' is not PLTIT"},
      {kAce, WithChecksum("PLTIT,HV,,,10,D,0,D,1,M"), "'PLTIT' is not PTNLA"},
      {kTru, WithChecksum("GPGGA,HV,,,10,D,0,D,1,M"), "address"},
      {kTru, "PLTIT,HV,,,10,D,0,D,1,M", "does not start with '$PLTIT,'"},
      {kTru, "150.0", "does not start"},
      {kTru, WithChecksum("PLTIT"), "field 1 (message): missing"},
      {kTru, WithChecksum("PLTIT,,1"), "field 1 (message): missing"},
      {kTru, WithChecksum("PLTIT,HV,,,10,D,0,D,1"), "9 fields, expected 10"},
      {kTru, WithChecksum("PLTIT,HV,,,10,D,0,D,1,M,7"), "11 fields, expected 10"},
      {kTru, WithChecksum("PLTIT,HV,,,10,D,0,D,1,K"), "field 9 (slope_distance unit): 'K'"},
      {kTru, WithChecksum("PLTIT,HV,,,10,D,0,D,1,"), "field 9 (slope_distance unit): ''"},
      {kTru, WithChecksum("PLTIT,HV,,,10,D,0,D,1,m"), "is not M, F or Y"},
      {kTru, WithChecksum("PLTIT,HV,,,10,D,0,D,x1,M"), "field 8 (slope_distance): 'x1'"},
      {kTru, WithChecksum("PLTIT,HV,,,10,D,0,D,0,M"), "field 8 (slope_distance): '0' is not > 0"},
      {kTru, WithChecksum("PLTIT,HV,,,10,D,0,D,-3,M"), "'-3' is below 0 m"},
      {kTru, WithChecksum("PLTIT,HV,,,10,D,0,D,nan,M"), "not a finite number"},
      {kTru, WithChecksum("PLTIT,HV,,,10,D,0,D,1e999,M"), "not a finite number"},
      {kTru, WithChecksum("PLTIT,HV,5,K,10,D,0,D,1,M"), "field 3 (horizontal_distance unit)"},
      {kTru, WithChecksum("PLTIT,HV,,,10,R,0,D,1,M"), "field 5 (azimuth unit): 'R' is not D"},
      {kTru, WithChecksum("PLTIT,HV,,,10,D,0,,1,M"), "field 7 (inclination unit)"},
      {kTru, WithChecksum("PLTIT,HV,,,10,D,91,D,1,M"),
       "field 6 (inclination): '91' is above 90 degrees"},
      {kTru, WithChecksum("PLTIT,HV,,,400,D,0,D,1,M"),
       "field 4 (azimuth): '400' is above 360 degrees"},
      {kTru, WithChecksum("PLTIT,HV,,,1 0,D,0,D,1,M"), "field 4 (azimuth)"},
      {kTru, "$PLTIT,HV," + std::string(200, '1') + ",M,10,D,0,D,1,M", "longer than 128"},
  };
  for (const Case& c : cases) {
    const RangefinderOutcome o = Not(c.format, c.line, RangefinderKind::kMalformed);
    EXPECT_NE(o.error.find(c.says), std::string::npos) << c.line << " -> " << o.error;
  }
}

// Example sentences printed in Laser Technology's public user manuals (TruPulse 200, UltraLyte):
// their checksums agree with this parser's (two other printed examples carry checksums that do
// not match their text, and are rightly rejected as such).
TEST(RangefinderSentence, PublishedManualExamplesDecode) {
  RangefinderReading r = Ok(kTru, "$PLTIT,HV,11.80,M,0.00,D,3.70,D,11.80,M*63");
  EXPECT_DOUBLE_EQ(r.slope_distance_m, 11.80);
  EXPECT_DOUBLE_EQ(*r.inclination_deg, 3.70);
  EXPECT_DOUBLE_EQ(*r.azimuth_deg, 0.0);  // a TruPulse 200's dummy azimuth
  r = Ok(kTru, "$PLTIT,HV,16.00,F,0.00,D,-1.20,D,16.00,F*49");
  EXPECT_DOUBLE_EQ(r.slope_distance_m, 16.0 * 0.3048);
  EXPECT_DOUBLE_EQ(*r.inclination_deg, -1.2);
  // Inclination only: no slope distance.
  Not(kTru, "$PLTIT,HV,,,0.00,D,29.10,D,,*5D", RangefinderKind::kNoRange);
  EXPECT_EQ(Not(kTru, "$PLTIT,HT,5.50,M*36", RangefinderKind::kOtherMessage).message, "HT");
  EXPECT_EQ(Not(kTru, "$PLTIT,ID,TP200,1.02,*73", RangefinderKind::kOtherMessage).message, "ID");
  // Space-only fields for the values a device does not measure.
  r = Ok(kTru, "$PLTIT,HV,27.5,F, , ,0.00,D,27.5,F*3D");
  EXPECT_DOUBLE_EQ(r.slope_distance_m, 27.5 * 0.3048);
  EXPECT_FALSE(r.azimuth_deg.has_value());
}

TEST(RangefinderSentence, TrailingCommaAndGons) {
  // The layout as some manuals print it: a comma between the last unit and '*'.
  EXPECT_DOUBLE_EQ(Ok(kTru, "$PLTIT,HV,11.80,M,0.00,D,3.70,D,11.80,M,*4F").slope_distance_m, 11.8);
  Not(kTru, WithChecksum("PLTIT,HV,11.80,M,0.00,D,3.70,D,11.80,M,,"), RangefinderKind::kMalformed);
  Not(kTru, WithChecksum("PLTIT,HV,11.80,M,0.00,D,3.70,D,11.80,M,x"), RangefinderKind::kMalformed);
  // Gons: 400 to the circle.
  const RangefinderReading g = Ok(kAce, WithChecksum("PTNLA,HV,,,100.0,G,10.0,G,50.00,M"));
  EXPECT_DOUBLE_EQ(*g.azimuth_deg, 90.0);
  EXPECT_DOUBLE_EQ(*g.inclination_deg, 9.0);
  Not(kAce, WithChecksum("PTNLA,HV,,,100.0,G,101.0,G,50.00,M"), RangefinderKind::kMalformed);
}

TEST(RangefinderSentence, FormatNames) {
  EXPECT_EQ(RangefinderFormatOf("pltit"), kTru);
  EXPECT_EQ(RangefinderFormatOf("ptnla"), kAce);
  EXPECT_FALSE(RangefinderFormatOf("lds").has_value());
  EXPECT_FALSE(RangefinderFormatOf("PLTIT").has_value());
  EXPECT_STREQ(RangefinderAddress(kTru), "PLTIT");
  EXPECT_STREQ(RangefinderAddress(kAce), "PTNLA");
}

// The committed sample streams: each line's kind and range, as their README lists them.
TEST(RangefinderSentence, SampleStreamsDecodeAsTheirReadmeSays) {
  const std::vector<RangefinderKind> kinds = {
      RangefinderKind::kReading,      RangefinderKind::kReading,  RangefinderKind::kOtherMessage,
      RangefinderKind::kReading,      RangefinderKind::kChecksum, RangefinderKind::kNoRange,
      RangefinderKind::kOtherMessage, RangefinderKind::kReading,  RangefinderKind::kReading,
      RangefinderKind::kReading};
  const std::vector<double> ranges = {150.0, 152.4, 152.019, 153.5, 154.0, 155.0};
  for (const auto& [file, format] :
       {std::pair{"trupulse_hv.nmea", kTru}, std::pair{"laserace_hv.nmea", kAce}}) {
    SCOPED_TRACE(file);
    // tests/data/rangefinder beside tests/data/nmea (LDST_SOURCE_DIR or the source folder).
    const std::optional<std::string> read =
        nmea::testing::ReadFile(nmea::testing::LogDir() + "/../rangefinder/" + file);
    ASSERT_TRUE(read.has_value());
    const std::string& text = *read;
    std::vector<RangefinderOutcome> outcomes;
    LineFramer framer(kMaxRangefinderSentenceLength);
    framer.Feed(text, false, [&](std::string_view line, bool too_long) {
      EXPECT_FALSE(too_long);
      outcomes.push_back(ParseRangefinderSentence(format, line));
    });
    framer.Finish([&](std::string_view, bool) { ADD_FAILURE() << "unterminated last line"; });
    ASSERT_EQ(outcomes.size(), kinds.size());
    std::vector<double> got;
    for (std::size_t i = 0; i < outcomes.size(); ++i) {
      EXPECT_EQ(outcomes[i].kind, kinds[i]) << "line " << i + 1 << ": " << outcomes[i].error;
      if (outcomes[i].reading) got.push_back(outcomes[i].reading->slope_distance_m);
    }
    ASSERT_EQ(got.size(), ranges.size());
    for (std::size_t i = 0; i < got.size(); ++i) EXPECT_NEAR(got[i], ranges[i], 1e-12);
  }
}

TEST(PointingCheck, BoundWrapAndDeclination) {
  geo::Attitude a;
  a.heading_rad = geo::DegToRad(40.0);
  a.pitch_rad = geo::DegToRad(-0.3);
  a.roll_rad = geo::DegToRad(25.0);  // roll turns about the beam: no effect
  PointingCheckOptions o;            // 5 deg, no declination
  PointingCheckResult r = CheckPointing(a, 40.5, -0.3, o);
  EXPECT_NEAR(r.azimuth_difference_deg, 0.5, 1e-9);
  EXPECT_NEAR(r.elevation_difference_deg, 0.0, 1e-9);
  EXPECT_FALSE(r.mismatch);
  EXPECT_TRUE(CheckPointing(a, 52.0, -0.3, o).mismatch);
  EXPECT_NEAR(CheckPointing(a, 52.0, -0.3, o).azimuth_difference_deg, 12.0, 1e-9);
  EXPECT_TRUE(CheckPointing(a, 40.0, 5.0, o).mismatch);     // 5.3 deg up
  EXPECT_FALSE(CheckPointing(a, 44.9, 4.6, o).mismatch);    // both inside 5 deg
  EXPECT_FALSE(CheckPointing(a, 400.0, -0.3, o).mismatch);  // modulo 360
  // Across north: heading 359 deg against a device reading of 2 deg is 3 deg off, not 357.
  a.heading_rad = geo::DegToRad(359.0);
  r = CheckPointing(a, 2.0, -0.3, o);
  EXPECT_NEAR(r.azimuth_difference_deg, 3.0, 1e-9);
  EXPECT_FALSE(r.mismatch);
  EXPECT_TRUE(CheckPointing(a, -10.0, -0.3, o).mismatch);
  // A magnetic compass 8 deg west of true: the declination brings it back inside the bound.
  a.heading_rad = geo::DegToRad(40.0);
  EXPECT_TRUE(CheckPointing(a, 48.0, -0.3, o).mismatch);
  o.declination_deg = -8.0;
  EXPECT_FALSE(CheckPointing(a, 48.0, -0.3, o).mismatch);
  o.bound_deg = 0.1;
  EXPECT_TRUE(CheckPointing(a, 48.2, -0.3, o).mismatch);
  // A device without a compass (dummy azimuth 0.00): the inclination alone is compared.
  PointingCheckOptions no_compass;
  no_compass.check_azimuth = false;
  EXPECT_FALSE(CheckPointing(a, 0.0, -0.3, no_compass).mismatch);
  EXPECT_EQ(CheckPointing(a, 0.0, -0.3, no_compass).azimuth_difference_deg, 0.0);
  EXPECT_TRUE(CheckPointing(a, 0.0, 6.0, no_compass).mismatch);
}

}  // namespace
}  // namespace ldst::ingest
