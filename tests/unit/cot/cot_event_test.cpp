#include "cot_event.hpp"

#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "cot_schema.hpp"
#include "rate_limiter.hpp"

namespace ldst::cot {
namespace {

using ldst::testing::CotSchema;
using ldst::testing::ParsedCotEvent;

ldst_TargetPosition Position() {
  ldst_TargetPosition p{};
  (void)bus::CopyToFixed(p.tracker_id, "tracker-1");
  (void)bus::CopyToFixed(p.target_id, "t7");
  (void)bus::CopyToFixed(p.calibration_id, "cal-42");
  p.calibration_version = 3;
  p.stamp_ns = 1'766'541'600'123'456'789;  // 2025-12-24T02:00:00.123456789Z
  p.lat_deg = 31.123456789;
  p.lon_deg = 121.987654321;
  p.height_m = 12.5;
  // EE 4, NN 1, EN 0 -> lambda_max 4, ce 2; UU 9 -> le 3. EU/NU large: a formula that took the
  // wrong block would show.
  const double cov[9] = {4.0, 0.0, 5.0, 0.0, 1.0, 6.0, 5.0, 6.0, 9.0};
  for (int i = 0; i < 9; ++i) p.cov_enu_m2[i] = cov[i];
  p.flags = ldst_TARGET_COVARIANCE_VALID | ldst_TARGET_CALIBRATED;
  p.observation_sequence = 99;
  return p;
}

TEST(CotErrors, CeIsTheLargerHorizontalEigenvalueRootAndLeTheVerticalSigma) {
  double ce = 0, le = 0;
  const double round[9] = {2.25, 0, 0, 0, 2.25, 0, 0, 0, 0.49};
  ErrorsFromCovariance(round, true, &ce, &le);
  EXPECT_DOUBLE_EQ(ce, 1.5);  // circular: the 1-sigma per axis
  EXPECT_DOUBLE_EQ(le, 0.7);
  // [3 1; 1 3]: eigenvalues 4 and 2.
  const double tilted[9] = {3, 1, 0, 1, 3, 0, 0, 0, 1};
  ErrorsFromCovariance(tilted, true, &ce, &le);
  EXPECT_DOUBLE_EQ(ce, 2.0);
  EXPECT_DOUBLE_EQ(le, 1.0);
  ErrorsFromCovariance(tilted, false, &ce, &le);
  EXPECT_EQ(ce, kUnknownError);
  EXPECT_EQ(le, kUnknownError);
  const double bad[9] = {NAN, 0, 0, 0, 1, 0, 0, 0, 1};
  ErrorsFromCovariance(bad, true, &ce, &le);
  EXPECT_EQ(ce, kUnknownError);
}

TEST(CotTime, UtcMillisecondsTruncated) {
  EXPECT_EQ(FormatCotTime(0), "1970-01-01T00:00:00.000Z");
  EXPECT_EQ(FormatCotTime(1'766'541'600'123'999'999), "2025-12-24T02:00:00.123Z");
  EXPECT_EQ(FormatCotTime(-1), "1969-12-31T23:59:59.999Z");
}

TEST(CotXml, TargetEventValidatesAndCarriesThePosition) {
  CotSchema schema;
  ASSERT_EQ(schema.error(), "");
  EventOptions options;
  options.site = "north";
  options.stale_s = 30;
  const CotEvent event = TargetEvent(Position(), options);
  ASSERT_TRUE(CheckEvent(event).ok());
  const std::string xml = WriteCotXml(event);
  ParsedCotEvent parsed;
  ASSERT_EQ(schema.Validate(xml, &parsed), "") << xml;
  EXPECT_EQ(parsed.event["version"], "2.0");
  EXPECT_EQ(parsed.event["uid"], "ldst.north.tracker-1.t7");
  EXPECT_EQ(parsed.event["type"], "a-u-G");
  EXPECT_EQ(parsed.event["how"], "m-c");
  EXPECT_EQ(parsed.event["time"], "2025-12-24T02:00:00.123Z");
  EXPECT_EQ(parsed.event["start"], parsed.event["time"]);
  EXPECT_EQ(parsed.event["stale"], "2025-12-24T02:00:30.123Z");
  EXPECT_EQ(parsed.point["lat"], "31.123456789");
  EXPECT_EQ(parsed.point["lon"], "121.987654321");
  EXPECT_EQ(parsed.point["hae"], "12.500");
  EXPECT_EQ(parsed.point["ce"], "2.000");
  EXPECT_EQ(parsed.point["le"], "3.000");
  EXPECT_EQ(parsed.contact["callsign"], "tracker-1/t7");
  EXPECT_EQ(parsed.ldst["tracker"], "tracker-1");
  EXPECT_EQ(parsed.ldst["target"], "t7");
  EXPECT_EQ(parsed.ldst["stamp_ns"], "1766541600123456789");
  EXPECT_EQ(parsed.ldst["observation_sequence"], "99");
  EXPECT_EQ(parsed.ldst["calibration_id"], "cal-42");
  EXPECT_EQ(parsed.ldst["calibration_version"], "3");
  EXPECT_EQ(parsed.ldst["calibrated"], "true");
}

TEST(CotXml, TrackerEventIsTheObserverWithItsSigma) {
  CotSchema schema;
  ldst_Observation o{};
  (void)bus::CopyToFixed(o.tracker_id, "tr<&>\"'");
  o.stamp_ns = 5'000'000'000;
  o.lat_deg = -33.5;
  o.lon_deg = -70.25;
  o.height_m = -10.0;
  o.sigma_position_m = 0.05;
  o.sequence = 7;
  const CotEvent event = TrackerEvent(o, CalibrationRef{}, EventOptions{});
  const std::string xml = WriteCotXml(event);
  ParsedCotEvent parsed;
  ASSERT_EQ(schema.Validate(xml, &parsed), "") << xml;
  EXPECT_EQ(parsed.event["uid"], "ldst.default.tr<&>\"'");  // escaped in the text, intact here
  EXPECT_EQ(parsed.event["type"], "a-f-G-E-S");
  EXPECT_EQ(parsed.event["how"], "m-g");
  EXPECT_EQ(parsed.point["ce"], "0.050");
  EXPECT_EQ(parsed.point["le"], "0.050");
  EXPECT_EQ(parsed.ldst.count("target"), 0u);
  EXPECT_EQ(parsed.ldst["calibrated"], "false");
  EXPECT_EQ(parsed.ldst["calibration_id"], "");
  o.sigma_position_m = -1.0;  // unknown
  const CotEvent unknown = TrackerEvent(o, CalibrationRef{}, EventOptions{});
  EXPECT_EQ(unknown.ce_m, kUnknownError);
  ASSERT_EQ(schema.Validate(WriteCotXml(unknown), &parsed), "");
  EXPECT_EQ(parsed.point["ce"], "9999999.000");
}

TEST(CotXml, SchemaRefusesWhatCotForbids) {
  CotSchema schema;
  CotEvent event = TargetEvent(Position(), EventOptions{});
  std::string xml = WriteCotXml(event);
  // The check can fail: a latitude out of range, a missing point attribute, a bad type.
  std::string out_of_range = xml;
  out_of_range.replace(out_of_range.find("lat=\"31."), 8, "lat=\"91.");
  EXPECT_NE(schema.Validate(out_of_range), "");
  std::string no_le = xml;
  no_le.erase(no_le.find(" le=\""), 12);
  EXPECT_NE(schema.Validate(no_le), "") << no_le;
  event.type = "a u G";
  EXPECT_NE(schema.Validate(WriteCotXml(event)), "");
}

TEST(CotXml, CheckEventRefusesPositionsCotCannotCarry) {
  CotEvent event = TargetEvent(Position(), EventOptions{});
  event.lat_deg = NAN;
  EXPECT_NE(CheckEvent(event).message().find("lat_deg"), std::string::npos);
  event = TargetEvent(Position(), EventOptions{});
  event.lon_deg = 181;
  EXPECT_NE(CheckEvent(event).message().find("lon_deg"), std::string::npos);
  event = TargetEvent(Position(), EventOptions{});
  event.hae_m = INFINITY;
  EXPECT_NE(CheckEvent(event).message().find("height_m"), std::string::npos);
}

TEST(RateLimiter, PerUidByStamp) {
  RateLimiter limiter(1'000'000'000);
  EXPECT_TRUE(limiter.Allow("a", 0));
  EXPECT_TRUE(limiter.Allow("b", 100));
  EXPECT_FALSE(limiter.Allow("a", 999'999'999));
  EXPECT_TRUE(limiter.Allow("a", 1'000'000'000));
  EXPECT_FALSE(limiter.Allow("a", 500));  // older than the last sent
  RateLimiter every(0);
  EXPECT_TRUE(every.Allow("a", 5));
  EXPECT_TRUE(every.Allow("a", 5));
}

}  // namespace
}  // namespace ldst::cot
