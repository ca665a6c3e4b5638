// Outputs are written whole or not at all, never over an input, and a
// refused or failed command leaves nothing behind (README, "Errors and exit
// codes"; issue 15, "Data loss and crashes"). The full-disk cases fill a
// small tmpfs for real and are skipped, with the reason, without root.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <set>
#include <string>

#include "cli/full_disk_support.h"
#include "cli/ingest_cli_support.h"
#include "cli_support.h"
#include "test_support.h"

namespace survey::testing {
namespace {

namespace fs = std::filesystem;

// The names in a folder, hidden ones included.
std::set<std::string> Names(const std::string& dir) {
  std::set<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.insert(e.path().filename().string());
  return names;
}

std::string Join(const std::set<std::string>& names) {
  std::string s;
  for (const auto& n : names) s += n + " ";
  return s;
}

// One small scene, its model and a store of it, made once for the suite.
class Outputs : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    shared_ = std::make_unique<TempDir>();
    image_ = SynthScene(*shared_, "scene", 240, 240);
    model_ = TrainSynthModel(*shared_, "scene");
    store_ = shared_->Path("s.gpkg");
    const CliResult r =
        RunSurvey("ingest --quiet --threads 1 --tile-size 256 --db " + store_ +
                      " --survey s --date 2011-06-01 --model " + model_ + " " + image_,
                  *shared_);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const CliResult e =
        RunSurvey("extract -q " + image_ + " -m " + model_ + " -o " + shared_->Path("pred.geojson"),
                  *shared_);
    ASSERT_EQ(e.exit_code, 0) << e.err;
  }
  static void TearDownTestSuite() { shared_.reset(); }

  void SetUp() override {
    out_ = tmp_.Path("out");
    fs::create_directories(out_);
  }
  // Copies a shared file into this test's folder (tests may damage theirs).
  std::string Copy(const std::string& from, const std::string& name) const {
    const std::string to = tmp_.Path(name);
    fs::copy_file(from, to, fs::copy_options::overwrite_existing);
    return to;
  }

  static std::unique_ptr<TempDir> shared_;
  static std::string image_, model_, store_;
  TempDir tmp_;
  std::string out_;  // the output folder, empty at the start
};

std::unique_ptr<TempDir> Outputs::shared_;
std::string Outputs::image_, Outputs::model_, Outputs::store_;

// An output that is an input, by any spelling, is refused with exit 2 and a
// line naming both options; the input stays byte-identical.
TEST_F(Outputs, AnOutputThatIsAnInputIsRefused) {
  const std::string db = Copy(store_, "s.gpkg");
  const std::string image = Copy(image_, "year1.tif");
  const std::string pred = Copy(shared_->Path("pred.geojson"), "pred.geojson");
  const std::string truth = shared_->Path("scene/year1_roads.geojson");
  fs::create_symlink(db, tmp_.Path("link.gpkg"));
  const std::string dot_db = "./" + fs::relative(db, fs::current_path()).string();
  const std::string db_bytes = Slurp(db), image_bytes = Slurp(image), pred_bytes = Slurp(pred);
  struct Case {
    std::string args, options;
  };
  const Case cases[] = {
      {"export-geojson --db " + db + " -o " + db, "-o"},
      {"export-geojson --db " + db + " -o " + tmp_.Path("link.gpkg"), "--db"},
      {"export-geojson --db " + db + " -o " + dot_db, "--db"},
      {"query --db " + db + " --bbox -180 -90 180 90 -o " + tmp_.Path("link.gpkg"), "--db"},
      {"classify " + image + " -m " + model_ + " -o " + image, "image"},
      {"classify " + image + " -m " + model_ + " -o " + tmp_.Path("c.tif") + " --truth " +
           shared_->Path("scene/year1_labels.tif") + " --report " + image,
       "--report"},
      {"extract " + image + " -m " + model_ + " -o " + image, "image"},
      {"extract " + image + " -m " + model_ + " -o " + model_, "--model"},
      {"eval --pred " + pred + " --truth " + truth + " --report " + pred, "--pred"},
      {"train -i " + image + " -l " + shared_->Path("scene/year1_labels.tif") + " -o " + image,
       "--image"},
  };
  const std::string model_bytes = Slurp(model_);
  for (const Case& c : cases) {
    SCOPED_TRACE(c.args);
    const CliResult r = RunSurvey(c.args, tmp_);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    ExpectOneErrorLine(r, "is the same file as");
    EXPECT_NE(r.err.find(c.options), std::string::npos) << r.err;
    EXPECT_TRUE(Slurp(db) == db_bytes) << "the store changed";
    EXPECT_TRUE(Slurp(image) == image_bytes) << "the image changed";
    EXPECT_TRUE(Slurp(pred) == pred_bytes) << "the prediction changed";
    EXPECT_TRUE(Slurp(model_) == model_bytes) << "the model changed";
  }
}

// A model nested 50,000 brackets deep (100 KB) is refused before the YAML
// reader recurses into it (it segfaulted), naming the file: exit 3.
TEST_F(Outputs, DeeplyNestedModelIsRefusedNotACrash) {
  const std::string deep = tmp_.Path("deep.yml");
  {
    std::ofstream out(deep);
    out << "%YAML:1.0\n---\nformat: survey-ml-classifier\nformat_version: 1\nclasses: "
        << std::string(50000, '[') << "\n";
  }
  CliResult r = RunSurvey("classify " + image_ + " -m " + deep + " -o " + out_ + "/c.tif", tmp_);
  EXPECT_EQ(r.exit_code, 3) << r.err;
  ExpectOneErrorLine(r, deep);
  ExpectOneErrorLine(r, "nested");
  r = RunSurvey("ingest -q --db " + out_ + "/s.gpkg --survey s --date 2011-06-01 --model " + deep +
                    " " + image_,
                tmp_);
  EXPECT_EQ(r.exit_code, 3) << r.err;
  ExpectOneErrorLine(r, deep);
  // Block sequences nest on one line too ("- - - ...").
  {
    std::ofstream out(deep);
    out << "%YAML:1.0\n---\nformat: survey-ml-classifier\nclasses:\n";
    for (int i = 0; i < 50000; ++i) out << "- ";
    out << "1\n";
  }
  r = RunSurvey("extract " + image_ + " -m " + deep + " -o " + out_ + "/f.geojson", tmp_);
  EXPECT_EQ(r.exit_code, 3) << r.err;
  ExpectOneErrorLine(r, deep);
  EXPECT_TRUE(Names(out_).empty()) << Join(Names(out_));
}

// `ingest --height-m nan|inf|1e12` is refused before anything is written:
// exit 2 naming the option, the store byte-identical.
TEST_F(Outputs, IngestRefusesBadTerrainBeforeWriting) {
  const std::string db = Copy(store_, "s.gpkg");
  const std::string bytes = Slurp(db);
  for (const std::string h : {"nan", "inf", "-inf", "1e12", "-20000"}) {
    SCOPED_TRACE(h);
    const CliResult r = RunSurvey("ingest -q --threads 1 --tile-size 256 --db " + db +
                                      " --survey t --date 2011-06-02 --model " + model_ +
                                      " --height-m " + h + " " + image_,
                                  tmp_);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    ExpectOneErrorLine(r, "--height-m");
    EXPECT_TRUE(Slurp(db) == bytes) << "the store changed";
    EXPECT_FALSE(fs::exists(db + "-wal"));
  }
  // Into a new store: none is created.
  const CliResult r = RunSurvey("ingest -q --db " + out_ +
                                    "/new.gpkg --survey t --date 2011-06-02 "
                                    "--height-m nan " +
                                    image_,
                                tmp_);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_TRUE(Names(out_).empty()) << Join(Names(out_));
}

TEST_F(Outputs, ClassifyRefusesBadClassifierOptions) {
  const CliResult r = RunSurvey(
      "classify " + image_ + " -m " + model_ + " -o " + out_ + "/c.tif --majority-passes 9", tmp_);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  ExpectOneErrorLine(r, "--majority-passes");
  EXPECT_TRUE(Names(out_).empty()) << Join(Names(out_));
}

// A failure in a late step leaves no output at all: the label TIFF and its
// PNGs go with a failed report or truth, the GeoJSON with a failed
// --debug-dir, and a folder given as the output file leaves no temporary.
TEST_F(Outputs, LateFailuresLeaveNothingBehind) {
  {
    std::ofstream file(tmp_.Path("a_file"));
    file << "x\n";
  }
  const std::string classify = "classify " + image_ + " -m " + model_ + " -o " + out_ + "/c.tif";
  const std::string truth = " --truth " + shared_->Path("scene/year1_labels.tif");
  struct Case {
    std::string args;
    int exit_code;
  };
  fs::create_directories(out_ + "/dir");
  const Case cases[] = {
      {classify + truth + " --report " + tmp_.Path("a_file/r.json"), 5},
      {classify + truth + " --report " + tmp_.Path("no/such/r.json"), 5},
      {classify + " --truth " + tmp_.Path("missing.tif"), 3},
      {classify + " --truth " + tmp_.Path("a_file"), 3},
      {classify + " --preview " + tmp_.Path("a_file/p.png"), 5},
      {"extract " + image_ + " -m " + model_ + " -o " + out_ + "/f.geojson --debug-dir " +
           tmp_.Path("a_file/stages"),
       5},
      {"extract " + image_ + " -m " + model_ + " -o " + out_ + "/dir", 5},
      {"extract " + image_ + " -m " + tmp_.Path("missing.yml") + " -o " + out_ +
           "/f.geojson --debug-dir " + out_ + "/new/stages",
       3},
      {"eval --pred " + shared_->Path("pred.geojson") + " --truth " +
           shared_->Path("scene/year1_roads.geojson") + " --report " + out_ + "/dir",
       5},
      {"export-geojson --db " + store_ + " -o " + out_ + "/dir", 5},
      {"query --db " + store_ + " --bbox -180 -90 180 90 -o " + out_ + "/dir", 5},
      {"train -i " + image_ + " -l " + shared_->Path("scene/year1_labels.tif") + " -o " + out_ +
           "/dir",
       5},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.args);
    const CliResult r = RunSurvey(c.args, tmp_);
    EXPECT_EQ(r.exit_code, c.exit_code) << r.err;
    ExpectOneErrorLine(r, "");
    EXPECT_EQ(r.err.find("Success"), std::string::npos) << r.err;
    EXPECT_EQ(Names(out_), std::set<std::string>{"dir"}) << Join(Names(out_));
    EXPECT_TRUE(fs::is_empty(out_ + "/dir"));
  }
}

// The outputs of a successful run, for comparison: classify writes its TIFF,
// PNGs and report together; extract its GeoJSON and stage folder.
TEST_F(Outputs, SuccessfulRunsWriteEveryOutput) {
  CliResult r =
      RunSurvey("classify -q " + image_ + " -m " + model_ + " -o " + out_ + "/c.tif --truth " +
                    shared_->Path("scene/year1_labels.tif") + " --report " + out_ + "/r.json",
                tmp_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = RunSurvey("extract -q " + image_ + " -m " + model_ + " -o " + out_ + "/f.geojson " +
                    "--debug-dir " + out_ + "/stages",
                tmp_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(
      Names(out_),
      (std::set<std::string>{"c.tif", "c.png", "c_overlay.png", "r.json", "f.geojson", "stages"}));
  EXPECT_EQ(Names(out_ + "/stages").size(), 6u) << Join(Names(out_ + "/stages"));
  EXPECT_NE(Slurp(out_ + "/r.json").find("overall_accuracy"), std::string::npos);
  // Again into the existing stage folder, which holds a file of the user's.
  { std::ofstream(out_ + "/stages/notes.txt") << "mine\n"; }
  r = RunSurvey("extract -q " + image_ + " -m " + model_ + " -o " + out_ + "/f.geojson " +
                    "--debug-dir " + out_ + "/stages",
                tmp_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(Names(out_ + "/stages").size(), 7u) << Join(Names(out_ + "/stages"));
  EXPECT_EQ(Names(out_).size(), 6u) << Join(Names(out_));
}

class OutputsFullDisk : public Outputs {
 protected:
  void SetUp() override {
    Outputs::SetUp();
    disk_ = std::make_unique<TmpfsDisk>(tmp_.Path("disk"), 1 << 20);
    if (!disk_->mounted()) GTEST_SKIP() << disk_->reason();
  }
  void TearDown() override { disk_.reset(); }
  std::unique_ptr<TmpfsDisk> disk_;
};

// `train -o M.yml` on a full disk: exit 5, the earlier model kept (it used
// to exit 0, print "wrote" and leave a 0-byte file in its place).
TEST_F(OutputsFullDisk, TrainKeepsTheEarlierModel) {
  const std::string model = disk_->dir() + "/model.yml";
  fs::copy_file(model_, model);
  disk_->Fill();
  const CliResult r = RunSurvey(
      "train -i " + image_ + " -l " + shared_->Path("scene/year1_labels.tif") + " -o " + model,
      tmp_);
  EXPECT_EQ(r.exit_code, 5) << r.err;
  ExpectOneErrorLine(r, "No space left on device");
  EXPECT_EQ(r.err.find("wrote"), std::string::npos) << r.err;
  EXPECT_TRUE(Slurp(model) == Slurp(model_)) << "the earlier model was replaced";
  EXPECT_EQ(Names(disk_->dir()), (std::set<std::string>{"ballast", "model.yml"}));
}

// Every verb that writes a file fails with exit 5 on a full disk and leaves
// no temporary, no partial file and no half scene.
TEST_F(OutputsFullDisk, EveryVerbLeavesNothingBehind) {
  const std::string d = disk_->dir();
  disk_->Fill();
  const std::string cases[] = {
      "extract " + image_ + " -m " + model_ + " -o " + d + "/f.geojson",
      "extract " + image_ + " -m " + model_ + " -o " + tmp_.Path("out/f.geojson") +
          " --debug-dir " + d + "/stages",
      "classify " + image_ + " -m " + model_ + " -o " + d + "/c.tif",
      "classify " + image_ + " -m " + model_ + " -o " + tmp_.Path("out/c.tif") + " --truth " +
          shared_->Path("scene/year1_labels.tif") + " --report " + d + "/r.json",
      "eval --pred " + shared_->Path("pred.geojson") + " --truth " +
          shared_->Path("scene/year1_roads.geojson") + " --report " + d + "/r.json",
      "export-geojson --db " + store_ + " -o " + d + "/e.geojson",
      "query --db " + store_ + " --bbox -180 -90 180 90 -o " + d + "/q.geojson",
      "synth --out " + d + "/scene --width-m 200 --height-m 200",
      "train -i " + image_ + " -l " + shared_->Path("scene/year1_labels.tif") + " -o " + d +
          "/m.yml",
  };
  for (const std::string& args : cases) {
    SCOPED_TRACE(args);
    const CliResult r = RunSurvey(args, tmp_);
    EXPECT_EQ(r.exit_code, 5) << r.err;
    ExpectOneErrorLine(r, "");
    EXPECT_EQ(Names(d), std::set<std::string>{"ballast"}) << Join(Names(d));
    EXPECT_TRUE(Names(out_).empty()) << Join(Names(out_));
  }
}

}  // namespace
}  // namespace survey::testing
