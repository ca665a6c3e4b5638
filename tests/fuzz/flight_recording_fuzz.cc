// A flight recording (flight/recording.h) as `survey navigate` reads it. The
// input is the recording's text files in the order truth.csv, imu.csv,
// imu_errors.csv, frames.csv, flight.json, camera.json, separated by lines
// "%%"; files it leaves out are those of a small valid recording written by
// RecordingWriter at start-up (two 32 x 24 frames). A recording that reads
// must have its frames read as well.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

#include "survey/flight/recording.h"

#include "fuzz_support.h"

namespace fs = std::filesystem;
namespace flight = survey::flight;

namespace {

const char* const kFiles[] = {
    "truth.csv", "imu.csv", "imu_errors.csv", "frames.csv", "flight.json", "camera.json"};

// The valid recording's files, in kFiles order.
std::vector<std::string> template_text;

std::string ReadText(const fs::path& path) {
  std::string text;
  if (FILE* f = std::fopen(path.c_str(), "rb")) {
    char buffer[4096];
    size_t n = 0;
    while ((n = std::fread(buffer, 1, sizeof buffer, f)) > 0) text.append(buffer, n);
    std::fclose(f);
  }
  return text;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  const fs::path dir = fs::path(survey::fuzz::ScratchDir()) / "recording";
  flight::RecordingMeta meta;
  meta.name = "fuzz";
  meta.origin = {-94.5, 37.0, 300.0};
  meta.imu_grade = flight::ImuGrade::Preset("consumer-mems");
  const auto camera = survey::geo::PinholeCamera::FromHfov(32, 24, 60.0);
  {
    flight::RecordingWriter writer(dir.string(), meta, camera);
    for (int i = 0; i < 3; ++i) {
      flight::TruthSample t;
      t.t_s = 0.01 * i;
      writer.AddTruth(t);
      flight::ImuSample s;
      s.t_s = t.t_s;
      s.accel_mps2.z() = -9.80665;
      flight::ImuErrors e;
      e.t_s = t.t_s;
      writer.AddImu(s, e);
    }
    const cv::Mat bgr(24, 32, CV_8UC3, cv::Scalar(90, 120, 150));
    const cv::Mat valid(24, 32, CV_8UC1, cv::Scalar(255));
    writer.AddFrame(0.0, bgr, valid);
    writer.AddFrame(0.02, bgr, valid);
    writer.Finish();
  }
  for (const char* name : kFiles) template_text.push_back(ReadText(dir / name));
  // Checked once: the template itself reads.
  flight::ReadRecording(dir.string());
  // make_corpus.py's seed: the whole template as one input.
  if (const char* seed = std::getenv("SURVEY_FUZZ_WRITE_SEED")) {
    std::string joined;
    for (size_t k = 0; k < template_text.size(); ++k) {
      joined += (k > 0 ? "\n%%\n" : "") + template_text[k];
    }
    std::ofstream(seed, std::ios::binary) << joined;
  }
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view input(reinterpret_cast<const char*>(data), size);
  const std::string dir = survey::fuzz::ScratchDir() + "/recording";
  size_t start = 0;
  for (size_t k = 0; k < std::size(kFiles); ++k) {
    std::string text = template_text[k];
    if (start != std::string_view::npos) {
      const size_t end = input.find("\n%%\n", start);
      text = std::string(input.substr(start, end == std::string_view::npos ? end : end - start));
      start = end == std::string_view::npos ? end : end + 4;
    }
    survey::fuzz::WriteScratchFile(std::string("recording/") + kFiles[k], text);
  }
  survey::fuzz::ExpectOnlyInputErrors([&] {
    const flight::Recording recording = flight::ReadRecording(dir);
    for (size_t i = 0; i < recording.frames.size(); ++i) flight::ReadFrame(recording, i);
  });
  return 0;
}
