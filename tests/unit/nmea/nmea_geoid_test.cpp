// Ellipsoidal heights from GGA and the geoid models (GTX reader, GeographicLib adapter, the
// GTX -> GeographicLib .pgm conversion). The EGM96 checks need Debian's proj-data
// (/usr/share/proj/egm96_15.gtx) and are skipped, saying so, without it.

#include <bit>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "nmea/geoid.hpp"
#include "nmea_test_util.hpp"
#include "temp_dir.hpp"

namespace ldst::nmea {
namespace {

constexpr const char* kDebianEgm96Gtx = "/usr/share/proj/egm96_15.gtx";

class ConstantGeoid final : public GeoidModel {
 public:
  explicit ConstantGeoid(double n) : n_(n) {}
  Result<double> GeoidSeparationM(double, double) const override { return n_; }
  const std::string& description() const override { return name_; }

 private:
  double n_;
  std::string name_ = "constant";
};

GgaFix Fix(std::optional<double> msl, std::optional<double> sep) {
  GgaFix fix;
  fix.time_of_day_s = 3600.0;
  fix.lat_deg = 42.0;
  fix.lon_deg = -88.0;
  fix.fix_quality = 1;
  fix.height_msl_m = msl;
  fix.geoid_separation_m = sep;
  return fix;
}

using ldst::testing::TempDir;

void PutBigEndian(std::string* out, std::uint64_t v, int bytes) {
  for (int i = bytes - 1; i >= 0; --i) out->push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
}

/// Write a GTX file: header then rows (south first) of float32.
void WriteGtx(const std::string& path, double lat0, double lon0, double dlat, double dlon, int rows,
              int cols, const std::vector<float>& values) {
  std::string bytes;
  PutBigEndian(&bytes, std::bit_cast<std::uint64_t>(lat0), 8);
  PutBigEndian(&bytes, std::bit_cast<std::uint64_t>(lon0), 8);
  PutBigEndian(&bytes, std::bit_cast<std::uint64_t>(dlat), 8);
  PutBigEndian(&bytes, std::bit_cast<std::uint64_t>(dlon), 8);
  PutBigEndian(&bytes, static_cast<std::uint32_t>(rows), 4);
  PutBigEndian(&bytes, static_cast<std::uint32_t>(cols), 4);
  for (const float v : values) PutBigEndian(&bytes, std::bit_cast<std::uint32_t>(v), 4);
  std::ofstream(path, std::ios::binary) << bytes;
}

/// A global 45-degree grid: 5 rows (-90..90), 8 columns (-180..135), value 0.1*lat + col.
std::vector<float> CoarseValues() {
  std::vector<float> v;
  for (int r = 0; r < 5; ++r) {
    for (int c = 0; c < 8; ++c) v.push_back(static_cast<float>(0.1 * (-90 + 45 * r) + c));
  }
  return v;
}

// --- heights -----------------------------------------------------------------------------------

TEST(NmeaHeight, SeparationFromGgaWins) {
  const ConstantGeoid geoid(-99.0);
  const auto h = EllipsoidalHeightFromGga(Fix(14.2, 1.8), &geoid);
  ASSERT_TRUE(h.ok()) << h.status().ToString();
  EXPECT_DOUBLE_EQ(h->height_m, 16.0);
  EXPECT_EQ(h->geoid_separation_m, 1.8);
  EXPECT_EQ(h->source, HeightSource::kGgaSeparation);
  const auto g = GeodeticFromGga(Fix(14.2, 1.8));
  ASSERT_TRUE(g.ok());
  EXPECT_DOUBLE_EQ(g->height_m, 16.0);
  EXPECT_EQ(g->lat_deg, 42.0);
}

TEST(NmeaHeight, MissingSeparationUsesTheModel) {
  const ConstantGeoid geoid(-33.5);
  const auto h = EllipsoidalHeightFromGga(Fix(221.921, std::nullopt), &geoid);
  ASSERT_TRUE(h.ok());
  EXPECT_DOUBLE_EQ(h->height_m, 221.921 - 33.5);
  EXPECT_EQ(h->source, HeightSource::kGeoidModel);
}

TEST(NmeaHeight, MissingSeparationWithoutModelIsAClearRejection) {
  const auto h = EllipsoidalHeightFromGga(Fix(221.921, std::nullopt), nullptr);
  ASSERT_FALSE(h.ok());
  EXPECT_EQ(h.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(h.status().message().find("no geoid model available"), std::string::npos)
      << h.status().message();
}

TEST(NmeaHeight, TwoDimensionalFixHasNoHeight) {
  const ConstantGeoid geoid(50.0);
  const auto h = EllipsoidalHeightFromGga(Fix(std::nullopt, std::nullopt), &geoid);
  ASSERT_FALSE(h.ok());
  EXPECT_EQ(h.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(h.status().message().find("2D fix, height unknown"), std::string::npos)
      << h.status().message();
  EXPECT_FALSE(GeodeticFromGga(Fix(std::nullopt, 1.0), &geoid).ok());
}

// --- GTX reader on a synthetic grid ------------------------------------------------------------

TEST(NmeaGtx, NodesInterpolationAndWrap) {
  TempDir tmp;
  const std::string path = tmp.File("coarse.gtx");
  WriteGtx(path, -90.0, -180.0, 45.0, 45.0, 5, 8, CoarseValues());
  const auto grid = GtxGeoidGrid::Load(path);
  ASSERT_TRUE(grid.ok()) << grid.status().ToString();
  const GtxGeoidGrid& g = **grid;
  EXPECT_EQ(g.rows(), 5);
  EXPECT_EQ(g.cols(), 8);
  EXPECT_TRUE(g.wraps_longitude());
  auto n = [&](double lat, double lon) {
    const auto v = g.GeoidSeparationM(lat, lon);
    EXPECT_TRUE(v.ok()) << v.status().ToString();
    return v.ok() ? *v : std::nan("");
  };
  EXPECT_NEAR(n(0.0, -180.0), 0.0 + 0.0, 1e-6);      // row 2, col 0
  EXPECT_NEAR(n(45.0, -90.0), 4.5 + 2.0, 1e-6);      // row 3, col 2
  EXPECT_NEAR(n(22.5, -157.5), 2.25 + 0.5, 1e-6);    // mid-cell
  EXPECT_NEAR(n(0.0, 157.5), 0.5 * 7.0, 1e-6);       // between col 7 and col 0 (wrap)
  EXPECT_NEAR(n(0.0, 180.0), n(0.0, -180.0), 1e-9);  // same meridian
  EXPECT_NEAR(n(0.0, 540.0), n(0.0, 180.0), 1e-9);
  EXPECT_NEAR(n(90.0, 0.0), 9.0 + 4.0, 1e-6);  // top row
  EXPECT_FALSE(g.GeoidSeparationM(91.0, 0.0).ok());
  EXPECT_FALSE(g.GeoidSeparationM(std::nan(""), 0.0).ok());
}

TEST(NmeaGtx, RegionalGridNoDataAndBadFiles) {
  TempDir tmp;
  // A 2 x 3 regional grid with one no-data node.
  const std::string regional = tmp.File("regional.gtx");
  WriteGtx(regional, 40.0, -90.0, 1.0, 1.0, 2, 3, {1.0F, 2.0F, 3.0F, 4.0F, 5.0F, -88.8888F});
  const auto grid = GtxGeoidGrid::Load(regional);
  ASSERT_TRUE(grid.ok());
  EXPECT_FALSE((*grid)->wraps_longitude());
  EXPECT_NEAR(*(*grid)->GeoidSeparationM(40.5, -89.5), 3.0, 1e-6);
  EXPECT_FALSE((*grid)->GeoidSeparationM(40.5, -88.5).ok());  // touches the no-data node
  EXPECT_FALSE((*grid)->GeoidSeparationM(39.0, -89.5).ok());  // south of the grid
  EXPECT_FALSE((*grid)->GeoidSeparationM(40.5, -80.0).ok());  // east of the grid

  EXPECT_EQ(GtxGeoidGrid::Load(tmp.File("missing.gtx")).status().code(), StatusCode::kNotFound);
  const std::string truncated = tmp.File("truncated.gtx");
  WriteGtx(truncated, -90.0, -180.0, 45.0, 45.0, 5, 8, std::vector<float>(39, 0.0F));
  EXPECT_EQ(GtxGeoidGrid::Load(truncated).status().code(), StatusCode::kInvalidArgument);
  const std::string bad_header = tmp.File("bad.gtx");
  WriteGtx(bad_header, -90.0, -180.0, -45.0, 45.0, 5, 8, CoarseValues());
  EXPECT_EQ(GtxGeoidGrid::Load(bad_header).status().code(), StatusCode::kInvalidArgument);
}

TEST(NmeaGtx, ConvertedPgmReadByGeographicLibAgrees) {
  TempDir tmp;
  const std::string gtx = tmp.File("coarse.gtx");
  WriteGtx(gtx, -90.0, -180.0, 45.0, 45.0, 5, 8, CoarseValues());
  const auto grid = GtxGeoidGrid::Load(gtx);
  ASSERT_TRUE(grid.ok());
  ASSERT_TRUE(WriteGeographicLibPgm(**grid, tmp.File("coarse.pgm"), "synthetic").ok());
  const auto geo = GeographicLibGeoid::Load("coarse", tmp.path().string(), /*cubic=*/false);
  ASSERT_TRUE(geo.ok()) << geo.status().ToString();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> lat(-89.9, 89.9);
  std::uniform_real_distribution<double> lon(-180.0, 180.0);
  for (int i = 0; i < 500; ++i) {
    const double la = lat(rng);
    const double lo = lon(rng);
    EXPECT_NEAR(*(*geo)->GeoidSeparationM(la, lo), *(*grid)->GeoidSeparationM(la, lo), 1e-3)
        << la << " " << lo;
  }
  // A regional grid cannot become a GeographicLib geoid.
  const std::string regional = tmp.File("regional.gtx");
  WriteGtx(regional, 40.0, -90.0, 1.0, 1.0, 2, 3, {1, 2, 3, 4, 5, 6});
  EXPECT_FALSE(WriteGeographicLibPgm(**GtxGeoidGrid::Load(regional), tmp.File("r.pgm"), "r").ok());
  EXPECT_EQ(GeographicLibGeoid::Load("nonexistent", tmp.path().string()).status().code(),
            StatusCode::kNotFound);
}

// --- EGM96 from Debian's proj-data -------------------------------------------------------------

// NGA's published check values for EGM96 (readme of the WW15MGH.GRD 15' grid, outintpt.dat).
struct NgaPoint {
  double lat_deg, lon_deg, n_m;
};
constexpr NgaPoint kNgaEgm96[] = {
    {38.6281550, 269.7791550, -31.628}, {-14.6212170, 305.0211140, -2.969},
    {46.8743190, 102.4487290, -43.575}, {-23.6174460, 133.8747120, 15.871},
    {38.6254730, 359.9995000, 50.066},  {-0.4667440, 0.0023000, 17.329},
};

TEST(NmeaEgm96, DebianGtxMatchesNgaCheckValues) {
  if (!std::filesystem::exists(kDebianEgm96Gtx)) {
    GTEST_SKIP() << kDebianEgm96Gtx << " missing: apt-get install proj-data";
  }
  const auto grid = GtxGeoidGrid::Load(kDebianEgm96Gtx);
  ASSERT_TRUE(grid.ok()) << grid.status().ToString();
  EXPECT_EQ((*grid)->rows(), 721);
  EXPECT_EQ((*grid)->cols(), 1440);
  for (const NgaPoint& p : kNgaEgm96) {
    // Bilinear on the 15' grid vs NGA's bicubic spline on the same grid: within 6 cm here.
    EXPECT_NEAR(*(*grid)->GeoidSeparationM(p.lat_deg, p.lon_deg), p.n_m, 0.06)
        << p.lat_deg << " " << p.lon_deg;
    EXPECT_NEAR(*(*grid)->GeoidSeparationM(p.lat_deg, p.lon_deg - 360.0), p.n_m, 0.06);
  }
}

TEST(NmeaEgm96, GeographicLibOnTheConvertedGrid) {
  if (!std::filesystem::exists(kDebianEgm96Gtx)) {
    GTEST_SKIP() << kDebianEgm96Gtx << " missing: apt-get install proj-data";
  }
  const auto grid = GtxGeoidGrid::Load(kDebianEgm96Gtx);
  ASSERT_TRUE(grid.ok());
  TempDir tmp;
  ASSERT_TRUE(WriteGeographicLibPgm(**grid, tmp.File("egm96-15.pgm"),
                                    "WGS84 EGM96, 15-minute grid (from PROJ egm96_15.gtx)")
                  .ok());
  const auto bilinear = GeographicLibGeoid::Load("egm96-15", tmp.path().string(), /*cubic=*/false);
  const auto cubic = GeographicLibGeoid::Load("egm96-15", tmp.path().string(), /*cubic=*/true);
  ASSERT_TRUE(bilinear.ok()) << bilinear.status().ToString();
  ASSERT_TRUE(cubic.ok()) << cubic.status().ToString();
  // Same nodes, same interpolation: equal up to the .pgm's 3 mm quantisation.
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> lat(-90.0, 90.0);
  std::uniform_real_distribution<double> lon(-180.0, 180.0);
  for (int i = 0; i < 2000; ++i) {
    const double la = lat(rng);
    const double lo = lon(rng);
    ASSERT_NEAR(*(*bilinear)->GeoidSeparationM(la, lo), *(*grid)->GeoidSeparationM(la, lo), 2e-3)
        << la << " " << lo;
  }
  // GeographicLib's cubic fit: within 1 cm of NGA's values (bilinear: within 6 cm).
  for (const NgaPoint& p : kNgaEgm96) {
    const double n = *(*cubic)->GeoidSeparationM(p.lat_deg, p.lon_deg);
    EXPECT_NEAR(n, p.n_m, 0.01) << p.lat_deg << " " << p.lon_deg;
  }
}

TEST(NmeaEgm96, DefaultModelFoundOrClearlyMissing) {
  const auto model = OpenDefaultGeoidModel();
  if (std::filesystem::exists(kDebianEgm96Gtx)) {
    ASSERT_TRUE(model.ok()) << model.status().ToString();
    EXPECT_NE((*model)->description().find("egm96"), std::string::npos) << (*model)->description();
    for (const NgaPoint& p : kNgaEgm96) {
      EXPECT_NEAR(*(*model)->GeoidSeparationM(p.lat_deg, p.lon_deg), p.n_m, 0.06);
    }
  } else {
    ASSERT_FALSE(model.ok());
    EXPECT_EQ(model.status().code(), StatusCode::kNotFound);
    EXPECT_NE(model.status().message().find("no geoid model available"), std::string::npos);
    EXPECT_NE(model.status().message().find("proj-data"), std::string::npos);
  }
}

}  // namespace
}  // namespace ldst::nmea
