#pragma once
// Shared by the ingest unit and integration tests: the real NMEA logs, gpsd's decoding of them
// (.chk), and running a log through the NMEA pose pipeline in-process.
//
// Pairing with gpsd (as tests/unit/nmea/nmea_logs_test.cpp): the TPV for a GGA line is the first
// TPV after it, before the next GGA, whose time of day equals the GGA's (gpsd's dates of rst39 are
// 1024 weeks off, so only the time of day is compared).

#include <cmath>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "aligner.hpp"
#include "nmea/stream_parser.hpp"
#include "nmea_pose.hpp"
#include "nmea_test_util.hpp"

namespace ldst::ingest::testing {

using nmea::testing::LogDir;
using nmea::testing::ReadFile;
using nmea::testing::Tpv;

using nmea::testing::Lines;

/// Milliseconds of the UTC day, the key gpsd and we share.
inline std::int64_t DayMs(double time_of_day_s) { return std::llround(time_of_day_s * 1000.0); }
inline std::int64_t DayMsOfStamp(std::int64_t utc_ns) {
  constexpr std::int64_t kDayNs = 86'400'000'000'000;
  const std::int64_t in_day = ((utc_ns % kDayNs) + kDayNs) % kDayNs;
  return (in_day + 500'000) / 1'000'000;
}

/// gpsd's TPV for every GGA of `log` that it reported, by the GGA's time of day (ms).
inline std::map<std::int64_t, Tpv> GpsdGgaFixes(const std::string& log) {
  std::map<std::int64_t, Tpv> fixes;
  const std::optional<std::string> text = ReadFile(LogDir() + "/" + log + ".chk");
  if (!text) return fixes;
  const std::vector<std::string> chk = Lines(*text);
  for (std::size_t i = 0; i < chk.size(); ++i) {
    const std::string& line = chk[i];
    if (line.size() < 7 || line[0] != '$' || line.substr(3, 3) != "GGA") continue;
    const std::optional<double> tod = nmea::testing::RawTimeOfDay(line);
    if (!tod) continue;
    for (std::size_t j = i + 1; j < chk.size(); ++j) {
      if (chk[j].size() >= 7 && chk[j][0] == '$' && chk[j].substr(3, 3) == "GGA") break;
      if (!nmea::testing::IsTpvLine(chk[j])) continue;
      Tpv tpv = nmea::testing::ParseTpv(chk[j]);
      if (tpv.time) {
        const auto iso = nmea::testing::ParseIsoTime(*tpv.time);
        if (!iso || std::abs(iso->second - *tod) > 1e-3) continue;
      }
      if (tpv.lat && tpv.lon) fixes.emplace(DayMs(*tod), tpv);
      break;
    }
  }
  return fixes;
}

struct LogPoses {
  std::vector<PoseReading> poses;  ///< one per GGA fix (the PoseSample fix rate)
  std::vector<AttitudeSample> attitudes;
  std::vector<PositionFix> fixes;
  nmea::StreamCounters stream;
  NmeaPoseCounters pose;
  std::uint64_t no_attitude_rejected = 0;  ///< fixes without attitude on both sides
  std::vector<std::string> rejections;
};

/// The whole log through NmeaStreamParser + NmeaPoseAssembler, and a pose at every fix from
/// PoseRangeAligner (the ingest's fix-rate PoseSample path).
inline LogPoses PosesFromLog(const std::string& log, const NmeaPoseOptions& options,
                             AlignerOptions alignment = {}) {
  LogPoses out;
  const std::optional<std::string> text = ReadFile(LogDir() + "/" + log);
  if (!text) return out;
  if (options.attitude == AttitudeSource::kFixed) alignment.fixed_attitude = FixedAttitude(options);
  nmea::NmeaStreamParser parser;
  NmeaPoseAssembler assembler(options);
  PoseRangeAligner aligner(alignment);
  std::vector<AlignedSighting> none;
  auto take = [&](const NmeaSamples& samples) {
    for (const AttitudeSample& a : samples.attitudes) {
      out.attitudes.push_back(a);
      aligner.AddAttitude(a, &none);
    }
    for (const PositionFix& f : samples.fixes) {
      out.fixes.push_back(f);
      aligner.AddPosition(f, &none);
      aligner.RequestPose(f.stamp_ns);
    }
  };
  auto on_line = [&](std::string_view, const nmea::ParseOutcome& o) {
    if (!o.ok()) return;
    const std::string before = assembler.last_rejection();
    NmeaSamples samples;
    assembler.Add(*o.sentence, &samples);
    take(samples);
    if (assembler.last_rejection() != before) out.rejections.push_back(assembler.last_rejection());
  };
  parser.Feed(*text, on_line);
  parser.Finish(on_line);
  NmeaSamples last;
  assembler.Finish(&last);
  take(last);
  aligner.Flush(&none);
  aligner.TakePoses(&out.poses);
  out.stream = parser.counters();
  out.pose = assembler.counters();
  out.no_attitude_rejected = aligner.counters().pose_queries_rejected;
  return out;
}

}  // namespace ldst::ingest::testing
