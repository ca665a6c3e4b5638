// Links two modules of an installed survey: creates a feature store, and runs
// the extraction core on a blank frame. Prints "consumer ok" and exits 0.
#include <cstdio>
#include <filesystem>
#include <string>

#include "survey/classify/default_model.h"
#include "survey/features/extract.h"
#include "survey/store/store.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: consumer STORE.gpkg\n");
    return 2;
  }
  std::filesystem::remove(argv[1]);
  survey::store::Store store(argv[1], survey::store::OpenMode::kCreate);
  const int version = store.schema_version();
  survey::raster::Image image;
  image.layout = survey::raster::BandLayout::kRgb;
  image.colour = cv::Mat(256, 256, CV_8UC3, cv::Scalar(90, 140, 60));
  image.valid = cv::Mat(256, 256, CV_8UC1, cv::Scalar(255));
  image.gsd_m = 0.5;
  survey::features::NetworkExtractor extractor(
      survey::classify::DefaultModel(survey::raster::BandLayout::kRgb),
      survey::features::ExtractOptions{});
  survey::features::ExtractResult result;
  extractor.Extract(image, 0.5, &result);
  std::printf("consumer ok: schema %d, %zu intersections on a blank frame\n",
              version,
              result.network.intersections.size());
  return version > 0 && result.network.intersections.empty() ? 0 : 1;
}
