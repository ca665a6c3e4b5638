// The diff's raster fallback for the misregistration (diff/raster_registration.h):
// a synthetic pair with a known shift (and a nodata square in the later year)
// is recovered; Puerto Rico pre/post, where neither intersections nor
// centrelines give it, comes out about 5 m north (skips without
// ../shared/data).
#include "survey/diff/raster_registration.h"

#include <gtest/gtest.h>

#include <cstdio>

#include "survey/raster/georef.h"
#include "survey/sim/scene.h"

#include "test_support.h"

namespace survey {
namespace {

TEST(RasterRegistration, RecoversASyntheticShift) {
  testing::TempDir tmp;
  sim::SceneOptions o;
  o.seed = 5;
  o.years = 2;
  o.misregistration_m = 0.0;
  o.later_shift_east_m = 2.4;
  o.later_shift_north_m = -1.8;
  o.later_nodata_m = 100.0;
  const sim::Scene scene = sim::GenerateScene(o);
  const std::string dir = tmp.Path("scene");
  sim::WriteScene(scene, dir);
  // The frame at the scene's centre.
  double lon = scene.epochs[0].georef.map_from_pixel.gt[0] + 0.5 * o.width_m;
  double lat = scene.epochs[0].georef.map_from_pixel.gt[3] - 0.5 * o.height_m;
  raster::CrsTransform(scene.epochs[0].georef.crs_wkt, raster::Wgs84Wkt()).Transform(&lon, &lat);
  const eval::LocalFrame frame(lon, lat);
  const ingest::Misregistration a = diff::EstimateMisregistrationFromRasters(
      dir + "/year1.tif", dir + "/year2.tif", frame, diff::RasterRegistrationOptions{});
  std::printf("synthetic: (%.2f, %.2f) m +- %.2f; %s\n",
              a.offset_m.x,
              a.offset_m.y,
              a.offset_sigma_m,
              a.note.c_str());
  ASSERT_EQ(a.method, "rasters") << a.note;
  // The later year shows a point x at x + shift: A undoes it.
  EXPECT_NEAR(a.offset_m.x, -2.4, 0.3);
  EXPECT_NEAR(a.offset_m.y, 1.8, 0.3);
  EXPECT_GT(a.offset_sigma_m, 0.0);
  EXPECT_LT(a.offset_sigma_m, 0.5);

  // The same raster twice: no shift.
  const ingest::Misregistration same = diff::EstimateMisregistrationFromRasters(
      dir + "/year1.tif", dir + "/year1.tif", frame, diff::RasterRegistrationOptions{});
  ASSERT_EQ(same.method, "rasters") << same.note;
  EXPECT_NEAR(same.offset_m.x, 0.0, 0.05);
  EXPECT_NEAR(same.offset_m.y, 0.0, 0.05);
}

TEST(RasterRegistration, PuertoRicoPrePostIsAboutFiveMetresNorth) {
  SURVEY_REQUIRE_DATA(pre, "puerto_rico/pr_2017_pre_utm19n.tif");
  SURVEY_REQUIRE_DATA(post, "puerto_rico/pr_2017_post_utm19n.tif");
  // The frame: near the images' centre (UTM 19N).
  double lon = 796698.0 + 256 * 0.305, lat = 2028907.47 - 256 * 0.305;
  raster::CrsTransform(
      "PROJCS[\"WGS 84 / UTM zone 19N\",GEOGCS[\"WGS 84\",DATUM[\"WGS_1984\",SPHEROID[\"WGS "
      "84\",6378137,298.257223563]],PRIMEM[\"Greenwich\",0],UNIT[\"degree\",0.0174532925199433]],"
      "PROJECTION[\"Transverse_Mercator\"],PARAMETER[\"latitude_of_origin\",0],PARAMETER["
      "\"central_meridian\",-69],PARAMETER[\"scale_factor\",0.9996],PARAMETER[\"false_easting\","
      "500000],PARAMETER[\"false_northing\",0],UNIT[\"metre\",1]]",
      raster::Wgs84Wkt())
      .Transform(&lon, &lat);
  const eval::LocalFrame frame(lon, lat);
  const ingest::Misregistration a =
      diff::EstimateMisregistrationFromRasters(pre, post, frame, diff::RasterRegistrationOptions{});
  std::printf("Puerto Rico: (%.2f, %.2f) m, covariance (%.3f, %.3f, %.3f) m^2; %s\n",
              a.offset_m.x,
              a.offset_m.y,
              a.offset_cov_m2[0],
              a.offset_cov_m2[1],
              a.offset_cov_m2[2],
              a.note.c_str());
  ASSERT_EQ(a.method, "rasters") << a.note;
  // Measured (2026-12-25): the post image's content 5.40 +- 0.22 m north and
  // 0.95 +- 0.61 m east of the pre image's.
  EXPECT_NEAR(a.offset_m.y, -5.2, 0.8);
  EXPECT_LT(std::abs(a.offset_m.x), 3.0);
  EXPECT_LT(std::sqrt(a.offset_cov_m2[2]), 0.5);
}

}  // namespace
}  // namespace survey
