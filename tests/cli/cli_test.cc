// Runs the real `survey` binary: exit codes, one-line errors, outputs.
#include <gdal_priv.h>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <array>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <sstream>

#include "survey/classify/classes.h"
#include "survey/raster/raster.h"
#include "survey/store/store.h"

#include "cli_support.h"
#include "store/store_support.h"
#include "test_support.h"

namespace survey {
namespace {

using testing::ExpectOneErrorLine;
using testing::RunSurvey;
using Result = testing::CliResult;

// A small georeferenced RGB image of four stripes and its label raster.
void WriteStripes(const testing::TempDir& tmp, bool gray = false) {
  const int w = 256, h = 128;
  cv::Mat image(h, w, CV_8UC3), labels(h, w, CV_8UC1);
  const cv::Scalar colours[4] = {{105, 108, 110}, {50, 120, 60}, {90, 60, 30}, {140, 170, 200}};
  cv::RNG rng(1);
  for (int k = 0; k < 4; ++k) {
    cv::Rect r(k * w / 4, 0, w / 4, h);
    image(r).setTo(colours[k]);
    labels(r).setTo(classify::kClasses[k]);
  }
  cv::Mat noise(h, w, CV_8UC3);
  rng.fill(noise, cv::RNG::UNIFORM, 0, 12);
  image += noise;
  raster::GeoRef ref = raster::GeoRef::FromEpsg(32615, 362000.0, 4105000.0, 0.5);
  raster::WriteGeoTiff(tmp.Path("rgb.tif"), image, ref);
  raster::WriteGeoTiff(tmp.Path("labels.tif"), labels, ref);
  cv::Mat g;
  cv::cvtColor(image, g, cv::COLOR_BGR2GRAY);
  raster::WriteGeoTiff(tmp.Path("gray.tif"), g, ref);
  cv::imwrite(tmp.Path("plain.png"), image);
  (void)gray;
}

// Trains m.yml from the stripes written by WriteStripes.
Result TrainStripes(const testing::TempDir& tmp) {
  return RunSurvey("train -i " + tmp.Path("rgb.tif") + " -l " + tmp.Path("labels.tif") + " -o " +
                       tmp.Path("m.yml"),
                   tmp);
}

TEST(Cli, HelpListsVerbsAndExitsZero) {
  testing::TempDir tmp;
  Result r = RunSurvey("--help", tmp);
  EXPECT_EQ(r.exit_code, 0);
  for (const char* verb : {"synth", "train", "classify"}) {
    EXPECT_NE(r.out.find(verb), std::string::npos) << verb;
  }
  r = RunSurvey("classify --help", tmp);
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("255 unclassified"), std::string::npos) << "class codes documented";
}

TEST(Cli, UsageErrorsExitTwo) {
  testing::TempDir tmp;
  Result r = RunSurvey("classify", tmp);
  EXPECT_EQ(r.exit_code, 2);
  ExpectOneErrorLine(r, "required");
  r = RunSurvey("frobnicate", tmp);
  EXPECT_EQ(r.exit_code, 2);
}

TEST(Cli, TrainClassifyRoundTrip) {
  testing::TempDir tmp;
  WriteStripes(tmp);
  Result r = TrainStripes(tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = RunSurvey("classify " + tmp.Path("rgb.tif") + " -m " + tmp.Path("m.yml") + " -o " +
                    tmp.Path("out.tif") + " --truth " + tmp.Path("labels.tif"),
                tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("\"overall_accuracy\""), std::string::npos) << r.out;
  raster::GeoRef ref;
  cv::Mat out = raster::ReadLabelRaster(tmp.Path("out.tif"), &ref);
  EXPECT_TRUE(ref.valid);
  EXPECT_DOUBLE_EQ(ref.map_from_pixel.gt[0], 362000.0);
  EXPECT_EQ(out.at<uint8_t>(64, 32), classify::kRoad);
  EXPECT_EQ(out.at<uint8_t>(64, 224), classify::kBackground);
  EXPECT_FALSE(cv::imread(tmp.Path("out.png")).empty());
  EXPECT_FALSE(cv::imread(tmp.Path("out_overlay.png")).empty());
}

// --adapt and the diagnostics: the report holds the class fractions, the
// out-of-domain figures and the adaptation's report; a brighter copy of the
// image (another sensor) is out of the model's domain, and adapting brings
// the road stripe back.
TEST(Cli, ClassifyAdaptAndDiagnostics) {
  testing::TempDir tmp;
  WriteStripes(tmp);
  ASSERT_EQ(TrainStripes(tmp).exit_code, 0);
  Result r = RunSurvey("classify " + tmp.Path("rgb.tif") + " -m " + tmp.Path("m.yml") + " -o " +
                           tmp.Path("out.tif") + " --report " + tmp.Path("report.json"),
                       tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string report = testing::Slurp(tmp.Path("report.json"));
  EXPECT_NE(report.find("\"class_fractions\""), std::string::npos) << report;
  EXPECT_NE(report.find("\"domain_ratio\""), std::string::npos) << report;
  EXPECT_NE(r.err.find("out of domain"), std::string::npos) << r.err;

  raster::GeoRef ref;
  const raster::Image image = raster::ReadImage(tmp.Path("rgb.tif"));
  cv::Mat bright;
  image.colour.convertTo(bright, CV_8U, 1.0, 25.0);
  raster::WriteGeoTiff(tmp.Path("bright.tif"), bright, image.georef);
  r = RunSurvey("classify " + tmp.Path("bright.tif") + " -m " + tmp.Path("m.yml") + " -o " +
                    tmp.Path("plain.tif") + " -q --majority-passes 0",
                tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = RunSurvey("classify " + tmp.Path("bright.tif") + " -m " + tmp.Path("m.yml") + " -o " +
                    tmp.Path("adapted.tif") + " --majority-passes 0 --adapt --report " +
                    tmp.Path("adapted.json"),
                tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("adapted ("), std::string::npos) << r.err;
  EXPECT_NE(testing::Slurp(tmp.Path("adapted.json")).find("\"adaptation\""), std::string::npos);
  const cv::Mat plain = raster::ReadLabelRaster(tmp.Path("plain.tif"), &ref);
  const cv::Mat adapted = raster::ReadLabelRaster(tmp.Path("adapted.tif"), &ref);
  const cv::Rect road(8, 8, 48, 112);  // inside the first stripe
  const int plain_road = cv::countNonZero(plain(road) == classify::kRoad);
  const int adapted_road = cv::countNonZero(adapted(road) == classify::kRoad);
  std::printf("road pixels of the road stripe: %d unadapted, %d adapted (of %d)\n",
              plain_road,
              adapted_road,
              road.area());
  EXPECT_GT(adapted_road, plain_road);
  EXPECT_GT(adapted_road, road.area() * 7 / 10);  // measured 77%

  // Bad adaptation options are usage errors naming the option.
  r = RunSurvey("classify " + tmp.Path("rgb.tif") + " -m " + tmp.Path("m.yml") + " -o " +
                    tmp.Path("x.tif") + " --adapt --adapt-relevance 0",
                tmp);
  EXPECT_NE(r.exit_code, 0);
  ExpectOneErrorLine(r, "relevance");
}

TEST(Cli, BadInputGetsOneLineAndExitThree) {
  testing::TempDir tmp;
  WriteStripes(tmp);
  Result r = RunSurvey("train -i " + tmp.Path("nope.tif") + " -l " + tmp.Path("labels.tif") +
                           " -o " + tmp.Path("m.yml"),
                       tmp);
  EXPECT_EQ(r.exit_code, 3);
  ExpectOneErrorLine(r, "no such file");

  {
    std::ofstream text(tmp.Path("notes.tif"));
    text << "not a raster\n";
  }
  r = RunSurvey("train -i " + tmp.Path("notes.tif") + " -l " + tmp.Path("labels.tif") + " -o " +
                    tmp.Path("m.yml"),
                tmp);
  EXPECT_EQ(r.exit_code, 3);
  ExpectOneErrorLine(r, "not a raster");

  // Empty label set.
  cv::Mat empty(128, 256, CV_8UC1, cv::Scalar(0));
  raster::WriteGeoTiff(tmp.Path("empty.tif"), empty, raster::GeoRef());
  r = RunSurvey("train -i " + tmp.Path("rgb.tif") + " -l " + tmp.Path("empty.tif") + " -o " +
                    tmp.Path("m.yml"),
                tmp);
  EXPECT_EQ(r.exit_code, 3);
  ExpectOneErrorLine(r, "empty label set");

  // A class with too few samples.
  cv::Mat few = raster::ReadLabelRaster(tmp.Path("labels.tif"));
  few(cv::Rect(128, 0, 64, 128)).setTo(0);
  few(cv::Rect(150, 50, 4, 4)).setTo(classify::kWater);
  raster::WriteGeoTiff(tmp.Path("few.tif"), few, raster::GeoRef());
  r = RunSurvey(
      "train -i " + tmp.Path("rgb.tif") + " -l " + tmp.Path("few.tif") + " -o " + tmp.Path("m.yml"),
      tmp);
  EXPECT_EQ(r.exit_code, 3);
  ExpectOneErrorLine(r, "class water has");
  EXPECT_FALSE(std::filesystem::exists(tmp.Path("m.yml"))) << "nothing written on failure";

  // Vector labels need georeferencing: a plain PNG has none.
  {
    std::ofstream gj(tmp.Path("roads.geojson"));
    gj << R"({"type":"FeatureCollection","features":[{"type":"Feature","properties":{},)"
          R"("geometry":{"type":"LineString","coordinates":[[-93.6,37.08],[-93.59,37.08]]}}]})";
  }
  r = RunSurvey("train -i " + tmp.Path("plain.png") + " --vector-labels " +
                    tmp.Path("roads.geojson") + " --gsd 0.5 -o " + tmp.Path("m.yml"),
                tmp);
  EXPECT_EQ(r.exit_code, 3);
  ExpectOneErrorLine(r, "georeferenced");
  // Nor does it have a pixel size.
  r = TrainStripes(tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = RunSurvey(
      "classify " + tmp.Path("plain.png") + " -m " + tmp.Path("m.yml") + " -o " + tmp.Path("o.tif"),
      tmp);
  EXPECT_EQ(r.exit_code, 3);
  ExpectOneErrorLine(r, "--gsd");
}

// A 100000 x 100000 label raster (10 GB of labels, a few kB as a sparse
// tiled GeoTIFF) for a 256 x 128 image: refused for its size before any
// pixel is allocated. Under a 3 GB address-space limit, so that reading it
// first fails (exit 1, out of memory) instead of filling this machine's RAM.
TEST(Cli, HugeLabelRasterIsRefusedBeforeItIsRead) {
  testing::TempDir tmp;
  WriteStripes(tmp);
  ASSERT_EQ(TrainStripes(tmp).exit_code, 0);
  {
    const char* options[] = {"SPARSE_OK=TRUE", "TILED=YES", nullptr};
    GDALDataset* ds = GetGDALDriverManager()->GetDriverByName("GTiff")->Create(
        tmp.Path("huge_labels.tif").c_str(),
        100000,
        100000,
        1,
        GDT_Byte,
        const_cast<char**>(options));
    ASSERT_NE(ds, nullptr);
    GDALClose(ds);
  }
#if defined(__SANITIZE_ADDRESS__)
  // ASan reserves terabytes of shadow memory, which an address-space ulimit
  // forbids (the program would not start); its own cap on one allocation
  // stands in for the ulimit there.
  const std::string limit =
      "export "
      "ASAN_OPTIONS=\"$ASAN_OPTIONS:max_allocation_size_mb=3000:allocator_may_return_null=1\"; ";
#else
  const std::string limit = "ulimit -v 3000000; ";
#endif
  Result r = RunSurvey("train -i " + tmp.Path("rgb.tif") + " -l " + tmp.Path("huge_labels.tif") +
                           " -o " + tmp.Path("m2.yml"),
                       tmp,
                       limit);
  EXPECT_EQ(r.exit_code, 3) << r.err;
  ExpectOneErrorLine(r, "100000x100000 labels do not match the 256x128 image");
  r = RunSurvey("classify " + tmp.Path("rgb.tif") + " -m " + tmp.Path("m.yml") + " -o " +
                    tmp.Path("c.tif") + " --truth " + tmp.Path("huge_labels.tif"),
                tmp,
                limit);
  EXPECT_EQ(r.exit_code, 3) << r.err;
  ExpectOneErrorLine(r, "100000x100000 labels do not match the 256x128 image");
}

TEST(Cli, ModelForAnotherBandLayoutIsRefused) {
  testing::TempDir tmp;
  WriteStripes(tmp);
  Result r = TrainStripes(tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = RunSurvey(
      "classify " + tmp.Path("gray.tif") + " -m " + tmp.Path("m.yml") + " -o " + tmp.Path("o.tif"),
      tmp);
  EXPECT_EQ(r.exit_code, 4);
  ExpectOneErrorLine(r, "band layout 'gray'");
  EXPECT_FALSE(std::filesystem::exists(tmp.Path("o.tif")));
}

}  // namespace
// The road-network issue's bad input for extract: a 1x1 image gives an empty
// network, an implausible GSD (too fine for any imagery, or too coarse for
// the model's Gabor wavelengths) one clear line and exit 3 or 4.
TEST(Cli, ExtractDegenerateImagesAndImplausibleGsd) {
  testing::TempDir tmp;
  WriteStripes(tmp);
  ASSERT_EQ(TrainStripes(tmp).exit_code, 0);
  cv::Mat one(1, 1, CV_8UC3, cv::Scalar(105, 108, 110));
  raster::WriteGeoTiff(
      tmp.Path("one.tif"), one, raster::GeoRef::FromEpsg(32615, 362000.0, 4105000.0, 0.5));
  Result r = RunSurvey("extract " + tmp.Path("one.tif") + " -m " + tmp.Path("m.yml") + " -o " +
                           tmp.Path("one.geojson"),
                       tmp);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  std::ifstream in(tmp.Path("one.geojson"));
  const std::string json((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(json.find("\"features\":[]"), std::string::npos) << json;
  r = RunSurvey("extract " + tmp.Path("rgb.tif") + " -m " + tmp.Path("m.yml") + " --gsd 0.01 -o " +
                    tmp.Path("fine.geojson"),
                tmp);
  EXPECT_EQ(r.exit_code, 3);
  ExpectOneErrorLine(r, "implausible ground sampling distance");
  r = RunSurvey("extract " + tmp.Path("rgb.tif") + " -m " + tmp.Path("m.yml") + " --gsd 20 -o " +
                    tmp.Path("coarse.geojson"),
                tmp);
  EXPECT_EQ(r.exit_code, 4);
  ExpectOneErrorLine(r, "Gabor wavelength");
  EXPECT_FALSE(std::ifstream(tmp.Path("coarse.geojson")).good());
}

// `survey query --format geojson` writes one FeatureCollection:
// intersections, then the roads touching the box, with or without either.
TEST(Cli, QueryGeoJsonIsOneCollection) {
  testing::TempDir tmp;
  const std::string db = tmp.Path("q.gpkg");
  {
    store::Store st(db, store::OpenMode::kCreate);
    const store::SurveyId s = st.CreateSurvey(testing::SampleSurvey("a"));
    st.WriteTile(
        s,
        "t0",
        {testing::SampleIntersection(10.0, 50.0), testing::SampleIntersection(10.001, 50.0)},
        {testing::SampleRoad({9.999, 50.0}, {10.01, 50.0})});
  }
  auto count = [](const std::string& text, const std::string& what) {
    size_t n = 0;
    for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
    return n;
  };
  const std::string kHead = "{\"type\":\"FeatureCollection\",\"features\":[";
  // Both intersections and the road.
  Result r = RunSurvey("query --db " + db + " --bbox 9.9995 49.9995 10.0015 50.0005", tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out.rfind(kHead + "{", 0), 0u) << r.out;
  EXPECT_EQ(count(r.out, "\"type\":\"Feature\""), 3u) << r.out;
  EXPECT_EQ(count(r.out, "\"Point\""), 2u);
  EXPECT_LT(r.out.rfind("\"Point\""), r.out.find("\"LineString\"")) << "intersections first";
  EXPECT_EQ(r.out.substr(r.out.size() - 3), "]}\n");
  // Only the road (no intersection in the box): no stray comma.
  r = RunSurvey("query --db " + db + " --bbox 10.004 49.9995 10.005 50.0005", tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out.rfind(kHead + "{", 0), 0u) << r.out;
  EXPECT_EQ(count(r.out, "\"type\":\"Feature\""), 1u) << r.out;
  EXPECT_EQ(count(r.out, "\"LineString\""), 1u) << r.out;
  // Nothing.
  r = RunSurvey("query --db " + db + " --bbox 11 51 11.001 51.001", tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, kHead + "]}\n");
}

}  // namespace survey
