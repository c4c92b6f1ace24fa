// The real receiver logs in tests/data/nmea against gpsd's independent decoding (.chk).
//
// Pairing: a .chk file interleaves every input sentence with the JSON gpsd emitted after it.
// gpsd reports a TPV at the end of its reporting cycle, so the TPV for a GGA or RMC line is the
// first TPV after that line, before the next sentence of the same type, whose time of day equals
// the sentence's (or that has no time at all: gpsd omits it before it knows a date).
//
// Dates: for rst39 (2014) and polarx2 (2012) gpsd's TPV dates are exactly 1024 GPS weeks (7168
// days) after the receivers' RMC/ZDA dates: gpsd "corrects" for a week-number rollover because
// the logs predate its build-time date. The test requires exactly that offset there and equality
// for the u-blox log (2019).

#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "nmea/geoid.hpp"
#include "nmea/stream_parser.hpp"
#include "nmea_test_util.hpp"

namespace ldst::nmea {
namespace {

using testing::IsTpvLine;
using testing::LogDir;
using testing::ParseIsoTime;
using testing::ParseTpv;
using testing::RawTimeOfDay;
using testing::ReadFile;
using testing::Tpv;

using testing::Lines;

struct ParsedLog {
  std::vector<Sentence> sentences;          // in order
  std::map<std::string, Sentence> by_line;  // GGA/RMC sentences by their raw text
  StreamCounters counters;
};

ParsedLog ParseLog(const std::string& name) {
  ParsedLog log;
  const auto text = ReadFile(LogDir() + "/" + name);
  EXPECT_TRUE(text.has_value()) << "cannot read " << LogDir() << "/" << name
                                << " (tests/data/nmea)";
  if (!text) return log;
  NmeaStreamParser parser;
  parser.Feed(*text, [&](std::string_view line, const ParseOutcome& outcome) {
    if (!outcome.ok()) return;
    log.sentences.push_back(*outcome.sentence);
    if (std::holds_alternative<GgaFix>(*outcome.sentence) ||
        std::holds_alternative<RmcFix>(*outcome.sentence)) {
      log.by_line.emplace(std::string(line), *outcome.sentence);
    }
  });
  parser.Finish([](std::string_view, const ParseOutcome&) {});
  log.counters = parser.counters();
  return log;
}

struct Expected {
  const char* log;
  int gga_fixes;     // GGA sentences yielded
  int gga_compared;  // ... paired with a gpsd TPV
  int rmc_fixes;
  int rmc_compared;
  int date_offset_days;     // gpsd TPV date - receiver date
  int hae_from_separation;  // GGA pairs: altHAE == alt + GGA geoid separation (1 mm)
  int hae_gpsd_geoid;       // GGA pairs without separation: gpsd used its own geoid model
  int no_height;            // GGA pairs with no altitude: 2D on both sides
};

struct Tally {
  int gga_fixes = 0, gga_compared = 0, rmc_fixes = 0, rmc_compared = 0, times_compared = 0,
      dates_compared = 0, hae_from_separation = 0, hae_gpsd_geoid = 0, no_height = 0;
  double max_latlon_diff_deg = 0.0;
  double max_geoid_vs_gpsd_m = 0.0;
};

class RealLogs : public ::testing::TestWithParam<Expected> {};

TEST_P(RealLogs, EveryFixAgreesWithGpsd) {
  const Expected& want = GetParam();
  const ParsedLog log = ParseLog(want.log);
  ASSERT_FALSE(log.sentences.empty());
  EXPECT_EQ(log.counters.checksum_errors, 0u);
  EXPECT_EQ(log.counters.malformed, 0u);
  EXPECT_EQ(log.counters.no_fix_skipped, 0u);

  const auto chk_text = ReadFile(LogDir() + "/" + want.log + ".chk");
  ASSERT_TRUE(chk_text.has_value()) << want.log << ".chk";
  const std::vector<std::string> chk = Lines(*chk_text);

  const auto geoid = OpenDefaultGeoidModel();  // optional: compared when present
  Tally t;
  for (const Sentence& s : log.sentences) {
    t.gga_fixes += std::holds_alternative<GgaFix>(s) ? 1 : 0;
    t.rmc_fixes += std::holds_alternative<RmcFix>(s) ? 1 : 0;
  }

  for (std::size_t i = 0; i < chk.size(); ++i) {
    const std::string& line = chk[i];
    if (line.size() < 7 || line[0] != '$') continue;
    const std::string type = line.substr(3, 3);
    if (type != "GGA" && type != "RMC") continue;
    SCOPED_TRACE(line);
    // Every GGA/RMC gpsd saw, we parsed (none of these logs has a no-fix GGA/RMC).
    const auto ours = log.by_line.find(line);
    ASSERT_NE(ours, log.by_line.end()) << "not yielded by NmeaStreamParser";
    const std::optional<double> tod = RawTimeOfDay(line);
    ASSERT_TRUE(tod.has_value());

    std::optional<Tpv> tpv;
    for (std::size_t j = i + 1; j < chk.size(); ++j) {
      if (chk[j].size() >= 7 && chk[j][0] == '$' && chk[j].substr(3, 3) == type) break;
      if (!IsTpvLine(chk[j])) continue;
      Tpv candidate = ParseTpv(chk[j]);
      if (candidate.time) {
        const auto iso = ParseIsoTime(*candidate.time);
        ASSERT_TRUE(iso.has_value()) << *candidate.time;
        if (std::abs(iso->second - *tod) > 1e-3) continue;
      }
      tpv = candidate;
      break;
    }
    if (!tpv) continue;
    ASSERT_TRUE(tpv->lat && tpv->lon);

    double lat = 0.0, lon = 0.0, our_tod = 0.0;
    std::optional<std::int64_t> utc;
    if (type == "GGA") {
      const GgaFix& fix = std::get<GgaFix>(ours->second);
      lat = fix.lat_deg;
      lon = fix.lon_deg;
      our_tod = fix.time_of_day_s;
      utc = fix.utc_ns;
      ++t.gga_compared;
      if (tpv->alt_msl) {
        ASSERT_TRUE(fix.height_msl_m.has_value());
        EXPECT_NEAR(*fix.height_msl_m, *tpv->alt_msl, 1e-3);
      }
      if (tpv->alt_hae) {
        ASSERT_TRUE(fix.height_msl_m.has_value());
        if (fix.geoid_separation_m) {
          const auto h = EllipsoidalHeightFromGga(fix);
          ASSERT_TRUE(h.ok()) << h.status().ToString();
          EXPECT_NEAR(h->height_m, *tpv->alt_hae, 1e-3);
          EXPECT_EQ(h->source, HeightSource::kGgaSeparation);
          ++t.hae_from_separation;
        } else {
          // gpsd filled the separation from its own coarse geoid table; ours comes from EGM96.
          ASSERT_TRUE(tpv->geoid_sep.has_value());
          EXPECT_NEAR(*tpv->alt_hae - *tpv->alt_msl, *tpv->geoid_sep, 1.5e-3);
          const auto no_model = EllipsoidalHeightFromGga(fix, nullptr);
          EXPECT_FALSE(no_model.ok());
          if (geoid.ok()) {
            const auto h = EllipsoidalHeightFromGga(fix, geoid->get());
            ASSERT_TRUE(h.ok()) << h.status().ToString();
            EXPECT_EQ(h->source, HeightSource::kGeoidModel);
            const double diff = std::abs(h->geoid_separation_m - *tpv->geoid_sep);
            t.max_geoid_vs_gpsd_m = std::max(t.max_geoid_vs_gpsd_m, diff);
            EXPECT_LT(diff, 1.0) << "EGM96 vs gpsd's geoid table";
          }
          ++t.hae_gpsd_geoid;
        }
      }
      if (!tpv->alt_hae && !tpv->alt_msl) {
        EXPECT_FALSE(fix.has_height()) << "gpsd reports no altitude";
        EXPECT_EQ(tpv->mode, 2);
        EXPECT_FALSE(EllipsoidalHeightFromGga(fix, geoid.ok() ? geoid->get() : nullptr).ok());
        ++t.no_height;
      }
    } else {
      const RmcFix& fix = std::get<RmcFix>(ours->second);
      lat = fix.lat_deg;
      lon = fix.lon_deg;
      our_tod = fix.time_of_day_s;
      utc = fix.utc_ns;
      ++t.rmc_compared;
    }
    EXPECT_NEAR(lat, *tpv->lat, 1e-9);
    EXPECT_NEAR(lon, *tpv->lon, 1e-9);
    t.max_latlon_diff_deg =
        std::max({t.max_latlon_diff_deg, std::abs(lat - *tpv->lat), std::abs(lon - *tpv->lon)});
    if (tpv->time) {
      const auto iso = ParseIsoTime(*tpv->time);
      EXPECT_NEAR(our_tod, iso->second, 1e-3);
      ++t.times_compared;
      if (utc) {
        const std::int64_t ns_per_day = 86'400'000'000'000;
        const std::int64_t our_day = *utc / ns_per_day;
        EXPECT_EQ(DaysSinceUnixEpoch(iso->first) - our_day, want.date_offset_days);
        EXPECT_NEAR(static_cast<double>(*utc - our_day * ns_per_day) * 1e-9, iso->second, 1e-3);
        ++t.dates_compared;
      }
    }
  }

  std::printf(
      "%s: GGA %d parsed, %d compared with gpsd; RMC %d parsed, %d compared; "
      "%d times (%d with date), altHAE from GGA separation %d, gpsd-geoid %d "
      "(EGM96 vs gpsd max %.3f m), 2D %d; max |dlat|,|dlon| %.2e deg\n",
      want.log, t.gga_fixes, t.gga_compared, t.rmc_fixes, t.rmc_compared, t.times_compared,
      t.dates_compared, t.hae_from_separation, t.hae_gpsd_geoid, t.max_geoid_vs_gpsd_m, t.no_height,
      t.max_latlon_diff_deg);
  EXPECT_EQ(t.gga_fixes, want.gga_fixes);
  EXPECT_EQ(t.gga_compared, want.gga_compared);
  EXPECT_EQ(t.rmc_fixes, want.rmc_fixes);
  EXPECT_EQ(t.rmc_compared, want.rmc_compared);
  EXPECT_EQ(t.hae_from_separation, want.hae_from_separation);
  EXPECT_EQ(t.hae_gpsd_geoid, want.hae_gpsd_geoid);
  EXPECT_EQ(t.no_height, want.no_height);
}

INSTANTIATE_TEST_SUITE_P(Nmea, RealLogs,
                         ::testing::Values(
                             // log                        GGA  cmp RMC cmp  date  sep gpsd 2D
                             Expected{"rst39.log", 40, 39, 4, 4, 7168, 0, 39, 0},
                             Expected{"ublox-zed-f9p-nmea.log", 29, 29, 29, 29, 0, 29, 0, 0},
                             Expected{"polarx2.log", 5, 5, 5, 5, 7168, 0, 0, 5}),
                         [](const ::testing::TestParamInfo<Expected>& param_info) {
                           std::string name = param_info.param.log;
                           return name.substr(0, name.find_first_of(".-"));
                         });

TEST(NmeaRealLogs, Rst39AttitudeFieldOrderAndHdtAgreement) {
  const ParsedLog log = ParseLog("rst39.log");
  int pashr = 0, stamped = 0, hdt = 0, hdt_matches = 0;
  std::optional<double> last_hdt;
  for (const Sentence& s : log.sentences) {
    if (const auto* h = std::get_if<HdtHeading>(&s)) {
      last_hdt = h->heading_deg;
      ++hdt;
    }
    const auto* att = std::get_if<PashrAttitude>(&s);
    if (att == nullptr) continue;
    ++pashr;
    stamped += att->utc_ns ? 1 : 0;
    // OxTS's accuracies are small positive degrees; heave is field 6, not an accuracy.
    ASSERT_TRUE(att->sigma_roll_deg && att->sigma_pitch_deg && att->sigma_heading_deg);
    EXPECT_GT(*att->sigma_heading_deg, *att->sigma_roll_deg);
    EXPECT_LT(*att->sigma_heading_deg, 1.0);
    EXPECT_EQ(att->gnss_quality, 1);
    EXPECT_EQ(att->ins_status, 0);
    // On whole seconds the receiver also sends $GPHDT, just before: the same true heading.
    if (last_hdt && att->time_of_day_s == std::floor(att->time_of_day_s)) {
      EXPECT_NEAR(att->heading_deg, *last_hdt, 1e-9) << att->time_of_day_s;
      ++hdt_matches;
      last_hdt.reset();
    }
  }
  EXPECT_EQ(pashr, 100);
  EXPECT_EQ(stamped, 99);  // the first PASHR precedes the first RMC: no date yet
  EXPECT_EQ(hdt, 4);
  EXPECT_EQ(hdt_matches, 3);  // the 4th HDT is the log's last-but-one line: no PASHR after it
  EXPECT_EQ(log.counters.unsupported, 0u);
}

TEST(NmeaRealLogs, HemiNoFixAndEmptyHeadingsAreCountedNeverZeroed) {
  const ParsedLog log = ParseLog("hemi.log");
  const StreamCounters& c = log.counters;
  // 215 GGA: 194 "$GPGGA,,,,,,0,..." no-fix, 21 real fixes. 215 HDT: 211 empty, 4 headings.
  EXPECT_EQ(c.no_fix_skipped, 194u);
  EXPECT_EQ(c.empty_field_skipped, 211u);
  EXPECT_EQ(c.unsupported, 215u);  // VTG
  EXPECT_EQ(c.comment_lines, 2u);
  EXPECT_EQ(c.checksum_errors, 0u);
  EXPECT_EQ(c.malformed, 0u);
  int gga = 0, hdt = 0, zda = 0;
  for (const Sentence& s : log.sentences) {
    if (const auto* fix = std::get_if<GgaFix>(&s)) {
      ++gga;
      EXPECT_NEAR(fix->lat_deg, 42.3637, 1e-3);
      EXPECT_NEAR(fix->lon_deg, -71.0324, 1e-3);
      ASSERT_TRUE(fix->utc_ns.has_value());  // ZDA dates the log
      EXPECT_EQ(CivilDateFromDays(*fix->utc_ns / 86'400'000'000'000), (CivilDate{2018, 9, 7}));
      const auto h = EllipsoidalHeightFromGga(*fix);
      ASSERT_TRUE(h.ok());
      EXPECT_NEAR(h->height_m, *fix->height_msl_m - 33.057, 0.3);
    } else if (const auto* heading = std::get_if<HdtHeading>(&s)) {
      ++hdt;
      EXPECT_GT(heading->heading_deg, 270.0);
    } else if (std::holds_alternative<ZdaTime>(s)) {
      ++zda;
    }
  }
  EXPECT_EQ(gga, 21);
  EXPECT_EQ(hdt, 4);
  EXPECT_EQ(zda, 108);
  EXPECT_EQ(c.sentences_ok, 21u + 4u + 108u);
}

}  // namespace
}  // namespace ldst::nmea
