// Times rendering one camera frame from georeferenced imagery (flight/render.h)
// on one thread: 640x480 and 1024x768, level and banked 30 degrees, 250 m
// above a generated 0.5 m suburb (a GeoTIFF in the temporary folder, read
// window by window). Includes the windowed read, the per-grid-node
// georegistration and the bilinear sampling; not the PNG write.
//   build/tools/flight_render_bench --benchmark_repetitions=5
//       --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>
#include <opencv2/core.hpp>

#include <cmath>
#include <filesystem>
#include <memory>

#include "survey/flight/recording.h"
#include "survey/flight/render.h"
#include "survey/geo/georegistration.h"
#include "survey/raster/raster.h"
#include "survey/sim/scene.h"

namespace {

using namespace survey;

struct Imagery {
  std::string path =
      (std::filesystem::temp_directory_path() / "survey_flight_render_bench.tif").string();
  geo::Geodetic centre;
  Imagery() {
    cv::setNumThreads(1);
    sim::SceneOptions o;
    o.years = 1;
    o.width_m = 1500.0;
    o.height_m = 1500.0;
    const sim::Scene scene = sim::GenerateScene(o);
    raster::WriteGeoTiff(path, scene.epochs[0].image, scene.epochs[0].georef);
    centre = geo::Georegistration(scene.epochs[0].georef).GeodeticFromPixel({1500, 1500});
  }
  ~Imagery() { std::filesystem::remove(path); }
};

const Imagery& GetImagery() {
  static const Imagery imagery;
  return imagery;
}

void BM_RenderFrame(benchmark::State& state) {
  const Imagery& im = GetImagery();
  const geo::LocalNed ned(im.centre);
  const auto camera = geo::PinholeCamera::FromHfov(
      static_cast<int>(state.range(0)), static_cast<int>(state.range(1)), 60.0);
  flight::FrameRenderer renderer(im.path, ned, 0.0, camera);
  const double roll = state.range(2) * M_PI / 180.0;
  int i = 0;
  for (auto _ : state) {
    // Along a line, so every frame reads a new window.
    const geo::CameraPose pose =
        geo::CameraPoseFromBody(Eigen::Vector3d(-200.0 + (i++ % 40) * 10.0, 0.0, -250.0),
                                flight::NedFromBodyRpy(roll, 0.0, 0.3));
    benchmark::DoNotOptimize(renderer.Render(pose));
  }
}
BENCHMARK(BM_RenderFrame)
    ->Args({640, 480, 0})
    ->Args({640, 480, 30})
    ->Args({1024, 768, 0})
    ->Args({1024, 768, 30})
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
