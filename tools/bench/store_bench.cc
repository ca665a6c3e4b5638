// Times the feature store: region queries on a store of 1M intersections
// (issue target: <= 50 us median for a +-100 m 3-sigma ellipse), the same
// through the aircraft's open path on a ship file of that store (issue 13:
// <= 40 us) and tile writes. Run as
//   build/tools/store_bench --benchmark_repetitions=10
//       --benchmark_report_aggregates_only=true
// The 1M stores are generated on first use into $TMPDIR/survey_store_bench*.gpkg
// (87 x 87 tiles of 132 uniformly random intersections over 40 x 40 km around
// Joplin, MO: 625 per km^2, a dense city) and reused while they hold them;
// generating one prints its insert rate on stderr. The tiled store writes the
// tiles as `survey ingest` does with its defaults on 0.45 m imagery (Joplin's):
// 1024 px cores, 461 m on the ground, one WriteTile each, row by row; the
// scattered one spreads every tile over the whole area, the worst case for
// page locality. The ship files (survey ship of the whole tiled store, 1 kB
// and 4 kB pages) go to $TMPDIR/survey_store_bench_ship_*.gpkg the same way;
// each open prints its time and the memory of its intersection index.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <map>
#include <memory>
#include <random>

#include "survey/export/ship.h"
#include "survey/store/ship_file.h"
#include "survey/store/store.h"
#include "survey/util/error.h"

namespace {

using namespace survey::store;

constexpr double kLon0 = -94.5, kLat0 = 37.08;
constexpr double kHalfSideM = 20000.0;

// Tile t of a kGrid x kGrid grid over the 40 x 40 km square (as an ingest
// writes them: spatially grouped), or with `scattered` points over the whole
// square (the worst case for page locality). 3-5 branches each.
constexpr int kGrid = 87;                              // 460 m tiles
constexpr int kTiles = kGrid * kGrid, kPerTile = 132;  // 0.9991M intersections
std::vector<IntersectionRecord> RandomTile(std::mt19937& rng, int t, int n, bool scattered) {
  const double dlat = kHalfSideM / 111000.0;
  const double dlon = dlat / std::cos(kLat0 * M_PI / 180.0);
  const double cell = 2.0 / kGrid;
  const double u0 = scattered ? -1.0 : -1.0 + cell * (t % kGrid);
  const double v0 = scattered ? -1.0 : -1.0 + cell * ((t / kGrid) % kGrid);
  const double size = scattered ? 2.0 : cell;
  std::uniform_real_distribution<double> u(0.0, size);
  std::vector<IntersectionRecord> tile(n);
  for (int k = 0; k < n; ++k) {
    IntersectionRecord& x = tile[k];
    x.position = {kLon0 + dlon * (u0 + u(rng)), kLat0 + dlat * (v0 + u(rng))};
    x.height_m = 290.0;
    const int branches = 3 + k % 3;
    for (int b = 0; b < branches; ++b) {
      x.branch_azimuths_deg.push_back(b * 360.0 / branches + 7.5);
      x.angle_gaps_deg.push_back(360.0 / branches);
      x.branch_widths_m.push_back(7.0);
    }
  }
  return tile;
}

std::string TempPath(const char* name) {
  return (std::filesystem::temp_directory_path() / name).string();
}

std::string BenchStorePath(bool scattered) {
  return TempPath(scattered ? "survey_store_bench_scattered.gpkg" : "survey_store_bench.gpkg");
}

// A new store at `path` (replacing any) with one survey; returns its id.
SurveyId CreateStore(const std::string& path, std::unique_ptr<Store>* store) {
  for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(path + suffix);
  *store = std::make_unique<Store>(path, OpenMode::kCreate);
  SurveyRecord survey;
  survey.name = "bench";
  survey.acquisition_date = "2011-01-01";
  survey.gsd_m = 0.3;
  return (*store)->CreateSurvey(survey);
}

void Generate(const std::string& path, bool scattered) {
  std::unique_ptr<Store> store;
  const SurveyId id = CreateStore(path, &store);
  std::mt19937 rng(1);
  std::vector<std::vector<IntersectionRecord>> tiles;
  for (int t = 0; t < kTiles; ++t) tiles.push_back(RandomTile(rng, t, kPerTile, scattered));
  const auto start = std::chrono::steady_clock::now();
  for (int t = 0; t < kTiles; ++t) store->WriteTile(id, "t" + std::to_string(t), tiles[t], {});
  store->FinishSurvey(id);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::fprintf(stderr,
               "store_bench: wrote %d intersections in %.1f s (%.0f rows/s) to %s\n",
               kTiles * kPerTile,
               s,
               kTiles * kPerTile / s,
               path.c_str());
}

Store& BenchStore(bool scattered) {
  static Store* stores[2] = {nullptr, nullptr};
  Store*& store = stores[scattered ? 1 : 0];
  if (store == nullptr) {
    const std::string path = BenchStorePath(scattered);
    bool ok = false;
    if (std::filesystem::exists(path)) {
      try {
        ok = Store(path, OpenMode::kReadOnly).Info().intersections == kTiles * kPerTile;
      } catch (const survey::Error&) {
      }
    }
    if (!ok) Generate(path, scattered);
    // Stores generated before surveys were finished here (ship needs it).
    Store(path, OpenMode::kReadWrite).FinishSurvey(1);
    // The matcher's mode for a shipped store: no locks per query.
    store = new Store(path, OpenMode::kImmutable);
  }
  return *store;
}

// The ship file of the whole tiled store with `page_size` byte pages, made
// by survey ship's library call on first use, opened by the aircraft's
// verified path (store::OpenShipFile) with the intersection index `index`.
const char* IndexName(ShipIndex index) {
  switch (index) {
    case ShipIndex::kNone:
      return "none (R-tree)";
    case ShipIndex::kPositions:
      return "positions";
    case ShipIndex::kDescriptors:
      return "descriptors";
  }
  return "?";
}

// A line of /proc/self/status ("VmRSS:", "VmHWM:") in MB; 0 if absent.
double ResidentMb(const char* field) {
  std::FILE* f = std::fopen("/proc/self/status", "r");
  if (f == nullptr) return 0.0;
  char line[256];
  double kb = 0.0;
  const size_t n = std::strlen(field);
  while (std::fgets(line, sizeof line, f) != nullptr) {
    if (std::strncmp(line, field, n) == 0) kb = std::atof(line + n);
  }
  std::fclose(f);
  return kb / 1024.0;
}

Store& ShipStore(int page_size, ShipIndex index) {
  static std::map<std::pair<int, ShipIndex>, Store*> stores;
  Store*& store = stores[{page_size, index}];
  if (store == nullptr) {
    const std::string path =
        TempPath(("survey_store_bench_ship_" + std::to_string(page_size) + ".gpkg").c_str());
    bool ok = false;
    try {
      ok = VerifyShipFile(path).intersections == kTiles * kPerTile;
    } catch (const survey::Error&) {
    }
    if (!ok) {
      BenchStore(false);  // generated if needed
      survey::exports::ShipOptions o;
      o.store_path = BenchStorePath(false);
      o.output = path;
      o.survey = "bench";
      o.overwrite = true;
      o.region.box = {-180.0, -90.0, 180.0, 90.0};
      o.write.page_size_bytes = page_size;
      const auto start = std::chrono::steady_clock::now();
      const survey::exports::ShipSummary s = survey::exports::Ship(o);
      std::fprintf(stderr,
                   "store_bench: shipped %lld intersections in %.1f s: %lld bytes (%.1f%% of the "
                   "store), %.1f B per intersection, to %s\n",
                   static_cast<long long>(s.manifest.intersections),
                   std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(),
                   static_cast<long long>(s.manifest.size_bytes),
                   100.0 * static_cast<double>(s.manifest.size_bytes) / s.store_bytes,
                   static_cast<double>(s.manifest.size_bytes) / s.manifest.intersections,
                   path.c_str());
    }
    ShipOpenOptions options;
    options.index = index;
    const double rss_before_mb = ResidentMb("VmRSS:");
    const auto start = std::chrono::steady_clock::now();
    const std::clock_t cpu_start = std::clock();
    store = new Store(OpenShipFile(path, nullptr, options));
    const ShipIndexInfo info = ShipIndexOf(*store);
    std::fprintf(
        stderr,
        "store_bench: verified and opened %s with index %s in %.0f ms (%.0f ms CPU); the index "
        "holds %lld intersections in %.1f MB; resident memory +%.1f MB (the file's pages read "
        "for the hash and checks count too), process peak %.1f MB\n",
        path.c_str(),
        IndexName(info.kind),
        1e3 * std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(),
        1e3 * static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC,
        static_cast<long long>(info.intersections),
        1e-6 * static_cast<double>(info.memory_bytes),
        ResidentMb("VmRSS:") - rss_before_mb,
        ResidentMb("VmHWM:"));
  }
  return *store;
}

// Query centres uniformly over the inner area, so every query is full.
std::vector<LonLat> Centres() {
  std::mt19937 rng(7);
  const double dlat = 0.9 * kHalfSideM / 111000.0;
  const double dlon = dlat / std::cos(kLat0 * M_PI / 180.0);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<LonLat> centres(4096);
  for (LonLat& c : centres) c = {kLon0 + dlon * u(rng), kLat0 + dlat * u(rng)};
  return centres;
}

// Centres 30 m apart along an east-west line (an aircraft at 60 m/s queried
// at 2 Hz): successive queries share pages, as the matcher's do.
std::vector<LonLat> Track() {
  const double step_deg = 30.0 / (111000.0 * std::cos(kLat0 * M_PI / 180.0));
  std::vector<LonLat> centres(1000);
  for (size_t k = 0; k < centres.size(); ++k) {
    centres[k] = {kLon0 - 0.15 + step_deg * static_cast<double>(k), kLat0 + 0.01};
  }
  return centres;
}

double ThreadCpuUs() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return 1e6 * static_cast<double>(t.tv_sec) + 1e-3 * static_cast<double>(t.tv_nsec);
}

// One untimed query per centre: the benchmarks time a long-lived
// connection (the matcher's), not the first touch of each page of the
// store's memory map, a minor page fault of several microseconds on this VM
// (a fresh connection's first pass over the 4096 centres was 1.7-2x
// slower).
void WarmUp(const Store& store, UncertaintyEllipse e, const std::vector<LonLat>& centres) {
  for (const LonLat& c : centres) {
    e.centre = c;
    benchmark::DoNotOptimize(store.QueryEllipse(e).data());
  }
}

void RunEllipsesOn(benchmark::State& state,
                   const Store& store,
                   const Eigen::Matrix2d& covariance_m2,
                   const std::vector<LonLat>& centres) {
  UncertaintyEllipse e;
  e.covariance_en_m2 = covariance_m2;
  e.sigma = 3.0;
  WarmUp(store, e, centres);
  size_t k = 0, found = 0;
  // Each query's thread CPU time (clock_gettime, ~20 ns a call here), for
  // the median the target is stated in: the benchmark's own figure
  // is the mean, which the rare slow query (a page fault, an interrupt)
  // pulls up.
  std::vector<double> cpu_us;
  cpu_us.reserve(1 << 20);
  for (auto _ : state) {
    e.centre = centres[k++ % centres.size()];
    const double before = ThreadCpuUs();
    const std::vector<IntersectionRecord> hits = store.QueryEllipse(e);
    if (cpu_us.size() < cpu_us.capacity()) cpu_us.push_back(ThreadCpuUs() - before);
    found += hits.size();
    benchmark::DoNotOptimize(hits.data());
  }
  state.counters["hits"] = benchmark::Counter(static_cast<double>(found) / state.iterations());
  if (!cpu_us.empty()) {
    std::nth_element(cpu_us.begin(), cpu_us.begin() + cpu_us.size() / 2, cpu_us.end());
    state.counters["median_cpu_us"] = cpu_us[cpu_us.size() / 2];
  }
}

void RunEllipses(benchmark::State& state,
                 const Eigen::Matrix2d& covariance_m2,
                 const std::vector<LonLat>& centres) {
  RunEllipsesOn(state, BenchStore(state.range(0) == 1), covariance_m2, centres);
}

// +-100 m at 3 sigma: sigma 33.3 m in both directions, at random centres
// (every query on cold pages) and along a track.
const Eigen::Matrix2d kCircle100m = Eigen::Matrix2d::Identity() * (100.0 / 3.0) * (100.0 / 3.0);
void BM_QueryEllipseCircle100m(benchmark::State& state) {
  RunEllipses(state, kCircle100m, Centres());
}
// Argument: 0 the tiled store, 1 the scattered one.
BENCHMARK(BM_QueryEllipseCircle100m)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

// The same on an ordinary read-only connection (locks the WAL index per
// query, as a reader during an ingest must).
void BM_QueryEllipseCircle100mReadOnly(benchmark::State& state) {
  BenchStore(false);  // generated if needed
  const Store store(BenchStorePath(false), OpenMode::kReadOnly);
  const std::vector<LonLat> centres = Centres();
  UncertaintyEllipse e;
  e.covariance_en_m2 = kCircle100m;
  WarmUp(store, e, centres);
  size_t k = 0;
  for (auto _ : state) {
    e.centre = centres[k++ % centres.size()];
    benchmark::DoNotOptimize(store.QueryEllipse(e).data());
  }
}
BENCHMARK(BM_QueryEllipseCircle100mReadOnly)->Unit(benchmark::kMicrosecond);

// Through the aircraft's open path: the ship file of the tiled store,
// verified and opened immutable (arguments: its page size, and the
// intersection index, store::ShipIndex: 0 none, the file's R-tree, as
// before the index; 1 positions; 2 descriptors, OpenShipFile's default).
Store& ShipStoreOf(const benchmark::State& state) {
  return ShipStore(static_cast<int>(state.range(0)), static_cast<ShipIndex>(state.range(1)));
}

void ShipArgs(benchmark::internal::Benchmark* b) {
  for (const int page : {1024, 4096}) {
    for (const int index : {0, 1, 2}) b->Args({page, index});
  }
}

void BM_QueryEllipseCircle100mShip(benchmark::State& state) {
  RunEllipsesOn(state, ShipStoreOf(state), kCircle100m, Centres());
}
BENCHMARK(BM_QueryEllipseCircle100mShip)->Apply(ShipArgs)->Unit(benchmark::kMicrosecond);

// Not a timing: every random and track centre's +-100 m query on the 1M
// ship file through each index against the R-tree path (record ids and
// positions), so a change of the index is checked at full size too. Fails
// (SkipWithError) on the first difference.
void BM_ShipIndexAgreesWithRTree(benchmark::State& state) {
  const int page = static_cast<int>(state.range(0));
  const Store& rtree = ShipStore(page, ShipIndex::kNone);
  std::vector<LonLat> centres = Centres();
  const std::vector<LonLat> track = Track();
  centres.insert(centres.end(), track.begin(), track.end());
  UncertaintyEllipse e;
  e.covariance_en_m2 = kCircle100m;
  size_t queries = 0, hits = 0;
  for (auto _ : state) {
    for (const ShipIndex index : {ShipIndex::kPositions, ShipIndex::kDescriptors}) {
      const Store& indexed = ShipStore(page, index);
      for (const LonLat& c : centres) {
        e.centre = c;
        const std::vector<IntersectionRecord> want = rtree.QueryEllipse(e);
        const std::vector<IntersectionRecord> got = indexed.QueryEllipse(e);
        bool same = got.size() == want.size();
        for (size_t k = 0; same && k < got.size(); ++k) {
          same = got[k].id == want[k].id && got[k].position == want[k].position &&
                 got[k].ecef_m == want[k].ecef_m &&
                 got[k].branch_azimuths_deg == want[k].branch_azimuths_deg;
        }
        if (!same) {
          state.SkipWithError("an index query differs from the R-tree path's");
          return;
        }
        ++queries;
        hits += want.size();
      }
    }
  }
  state.counters["queries"] = static_cast<double>(queries);
  state.counters["hits"] = static_cast<double>(hits);
}
BENCHMARK(BM_ShipIndexAgreesWithRTree)->Arg(1024)->Iterations(1)->Unit(benchmark::kMillisecond);

void BM_QueryEllipseCircle100mShipTrack(benchmark::State& state) {
  RunEllipsesOn(state, ShipStoreOf(state), kCircle100m, Track());
}
BENCHMARK(BM_QueryEllipseCircle100mShipTrack)->Apply(ShipArgs)->Unit(benchmark::kMicrosecond);

void BM_QueryEllipseCircle100mTrack(benchmark::State& state) {
  RunEllipses(state, kCircle100m, Track());
}
BENCHMARK(BM_QueryEllipseCircle100mTrack)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

// Elongated and rotated: 3-sigma semi-axes 150 m and 30 m at 30 degrees.
void BM_QueryEllipseElongated(benchmark::State& state) {
  const double a = M_PI / 6.0;
  Eigen::Matrix2d r;
  r << std::cos(a), -std::sin(a), std::sin(a), std::cos(a);
  const Eigen::Vector2d sigmas(50.0, 10.0);
  Eigen::Matrix2d c = r * sigmas.cwiseProduct(sigmas).asDiagonal() * r.transpose();
  c(1, 0) = c(0, 1);
  RunEllipses(state, c, Centres());
}
BENCHMARK(BM_QueryEllipseElongated)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

void BM_QueryBox1km(benchmark::State& state) {
  Store& store = BenchStore(state.range(0) == 1);
  const std::vector<LonLat> centres = Centres();
  const double dlat = 500.0 / 111000.0, dlon = dlat / std::cos(kLat0 * M_PI / 180.0);
  size_t k = 0, found = 0;
  for (auto _ : state) {
    const LonLat c = centres[k++ % centres.size()];
    const auto hits =
        store.QueryBox({c.lon_deg - dlon, c.lat_deg - dlat, c.lon_deg + dlon, c.lat_deg + dlat});
    found += hits.size();
    benchmark::DoNotOptimize(hits.data());
  }
  state.counters["hits"] = benchmark::Counter(static_cast<double>(found) / state.iterations());
}
BENCHMARK(BM_QueryBox1km)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

// One WriteTile of 1000 intersections (one transaction) into a growing store.
void BM_WriteTile1000(benchmark::State& state) {
  std::unique_ptr<Store> store;
  const SurveyId id = CreateStore(TempPath("survey_store_bench_write.gpkg"), &store);
  std::mt19937 rng(3);
  const std::vector<IntersectionRecord> tile = RandomTile(rng, 0, 1000, false);
  int t = 0;
  for (auto _ : state) store->WriteTile(id, "t" + std::to_string(t++), tile, {});
  state.SetItemsProcessed(state.iterations() * 1000);
}
BENCHMARK(BM_WriteTile1000)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
