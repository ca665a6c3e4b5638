// A synthetic two-year scene on disk with a model trained on year 1, shared
// by the ingest tests (generated once per test binary).
#pragma once

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>

#include "survey/classify/training.h"
#include "survey/sim/scene.h"
#include "survey/store/store.h"

#include "sim_support.h"

namespace survey::testing {

struct IngestScene {
  std::string dir, year1, year2, model;
  sim::Scene scene;
};

// The scene's folder: one per process (ctest runs tests in parallel
// processes), removed at exit.
inline const std::string& IngestSceneDir() {
  static const struct Dir {
    std::string path = (std::filesystem::temp_directory_path() /
                        ("survey_ingest_scene_" + std::to_string(::getpid())))
                           .string();
    ~Dir() {
      if (!std::getenv("SURVEY_KEEP_TEST_OUTPUT")) std::filesystem::remove_all(path);
    }
  } dir;
  return dir.path;
}

inline const IngestScene& SharedIngestScene() {
  static const IngestScene s = [] {
    IngestScene r;
    r.dir = IngestSceneDir();
    sim::SceneOptions o;
    o.seed = 3;
    o.years = 2;
    r.scene = sim::GenerateScene(o);
    sim::WriteScene(r.scene, r.dir);
    r.year1 = r.dir + "/year1.tif";
    r.year2 = r.dir + "/year2.tif";
    r.model = r.dir + "/model.yml";
    classify::Train({TrainingImageFromEpoch(r.scene.epochs[0], o.gsd_m)}, {}).Save(r.model);
    return r;
  }();
  return s;
}

// Every feature of a survey as comparable text (positions to 1e-9 degrees),
// ids included: equal stores give equal strings.
inline std::string StoreContent(const std::string& path, const std::string& survey) {
  store::Store st(path, store::OpenMode::kReadOnly);
  const auto s = st.FindSurvey(survey);
  if (!s) return "no survey";
  std::string out;
  char buf[256];
  for (const auto& r : st.Intersections(s->id)) {
    std::snprintf(buf,
                  sizeof buf,
                  "I%lld %.9f %.9f %d L%lld P%d|",
                  (long long)r.id,
                  r.position.lon_deg,
                  r.position.lat_deg,
                  r.n_branches(),
                  (long long)r.lineage_id,
                  r.persistence);
    out += buf;
  }
  for (const auto& r : st.Roads(s->id)) {
    std::snprintf(buf,
                  sizeof buf,
                  "R%lld n%zu %.9f %.9f %.3f %lld %lld|",
                  (long long)r.id,
                  r.polyline.size(),
                  r.polyline.front().lon_deg,
                  r.polyline.back().lat_deg,
                  r.length_m,
                  (long long)r.ends[0].stored_id,
                  (long long)r.ends[1].stored_id);
    out += buf;
  }
  return out;
}

}  // namespace survey::testing
