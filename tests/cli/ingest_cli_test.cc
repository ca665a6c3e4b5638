// `survey ingest` on bad input: one `survey: error:` line, the documented
// exit code (README "Feature store and ingest"), and the store left as it was.
#include <gdal_priv.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "survey/store/store.h"

#include "cli/ingest_cli_support.h"
#include "cli_support.h"
#include "test_support.h"

namespace survey::testing {
namespace {

// A small scene (600x400 px) ingested once as survey "a" into tmp/store.gpkg.
class IngestCliBadInput : public ::testing::Test {
 protected:
  void SetUp() override {
    image_ = SynthScene(tmp_, "scene", 300, 200);
    store_ = tmp_.Path("store.gpkg");
    const CliResult r = RunSurvey(Ingest("a") + image_, tmp_);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    ASSERT_FALSE(std::filesystem::exists(store_ + "-wal")) << "closed cleanly";
  }
  std::string Ingest(const std::string& survey, const std::string& db = "") const {
    return "ingest --quiet --db " + (db.empty() ? store_ : db) + " --survey " + survey +
           " --date 2011-06-01 ";
  }
  // Runs `args` and checks: exit code, one error line with `fragment`, and
  // the store file byte-identical, with no WAL left beside it.
  void ExpectRefused(const std::string& args,
                     int code,
                     const std::string& fragment,
                     const std::string& db) {
    const std::string before = Slurp(db);
    ASSERT_FALSE(before.empty()) << db;
    const CliResult r = RunSurvey(args, tmp_);
    EXPECT_EQ(r.exit_code, code) << r.err;
    ExpectOneErrorLine(r, fragment);
    EXPECT_TRUE(Slurp(db) == before) << db << " changed";
    EXPECT_FALSE(std::filesystem::exists(db + "-wal")) << db << "-wal left behind";
  }

  TempDir tmp_;
  std::string image_, store_;
};

TEST_F(IngestCliBadInput, InfoPrintsTheExtractionParametersOfEachSurvey) {
  ASSERT_EQ(RunSurvey(Ingest("b") + "--spur-length-m 12.5 " + image_, tmp_).exit_code, 0);
  const CliResult r = RunSurvey("info --db " + store_, tmp_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("\"extraction_parameters\": {"), r.out.rfind("\"extraction_parameters\": {"))
      << "one per survey, so two different finds";
  const size_t b = r.out.find("\"name\": \"b\"");
  ASSERT_NE(b, std::string::npos) << r.out;
  // Survey a has the default 10 m, b the 12.5 m it was ingested with.
  EXPECT_LT(r.out.find("\"spur_length_m\":10"), b) << r.out;
  EXPECT_GT(r.out.find("\"spur_length_m\":12.5"), b) << r.out;
}

TEST_F(IngestCliBadInput, ExistingSurveyNameExitsThree) {
  ExpectRefused(Ingest("a") + image_, 3, "a survey named 'a' already exists", store_);
  // Still one survey, still complete.
  store::Store st(store_, store::OpenMode::kReadOnly);
  ASSERT_EQ(st.Surveys().size(), 1u);
  EXPECT_EQ(st.Surveys()[0].status, store::SurveyStatus::kComplete);
}

TEST_F(IngestCliBadInput, StoreThatIsNotAGeoPackageExitsThree) {
  const std::string text = tmp_.Path("notes.gpkg");
  {
    std::ofstream out(text);
    out << "these are not the features you are looking for\n";
  }
  ExpectRefused(Ingest("b", text) + image_, 3, "notes.gpkg", text);
  // A plain SQLite database (no GeoPackage application_id).
  const std::string plain = tmp_.Path("plain.sqlite");
  {
    GDALAllRegister();
    GDALDriver* drv = GetGDALDriverManager()->GetDriverByName("SQLite");
    ASSERT_NE(drv, nullptr);
    GDALDataset* ds = drv->Create(plain.c_str(), 0, 0, 0, GDT_Unknown, nullptr);
    ASSERT_NE(ds, nullptr);
    OGRLayer* layer = ds->CreateLayer("points", nullptr, wkbPoint, nullptr);
    ASSERT_NE(layer, nullptr);
    GDALClose(ds);
  }
  ExpectRefused(Ingest("b", plain) + image_, 3, "not a GeoPackage", plain);
}

TEST_F(IngestCliBadInput, MixedCrsExitsThree) {
  // Two tiny adjacent GeoTIFFs, one in UTM 15N and one in UTM 16N.
  const std::string a = tmp_.Path("utm15.tif"), b = tmp_.Path("utm16.tif");
  WriteTinyGeoTiff(a, 32615, 362000.0, 4105000.0);
  WriteTinyGeoTiff(b, 32616, 362032.0, 4105000.0);
  ExpectRefused(Ingest("b") + a + " " + b, 3, "mixed coordinate reference systems", store_);
  // Into a new store: refused before the store is created.
  const CliResult r = RunSurvey(Ingest("b", tmp_.Path("new.gpkg")) + a + " " + b, tmp_);
  EXPECT_EQ(r.exit_code, 3);
  ExpectOneErrorLine(r, "reproject the inputs to one CRS");
  EXPECT_FALSE(std::filesystem::exists(tmp_.Path("new.gpkg")));
}

TEST_F(IngestCliBadInput, ReadOnlyStoreExitsFive) {
  std::filesystem::permissions(store_,
                               std::filesystem::perms::owner_read |
                                   std::filesystem::perms::group_read |
                                   std::filesystem::perms::others_read);
  std::string prefix;
  if (geteuid() == 0) {
    // Root writes through file permissions: run the tool as nobody, who can
    // read the store but not write it (nor the folder, so no WAL either).
    if (std::system("setpriv --version >/dev/null 2>&1") != 0) {
      GTEST_SKIP() << "running as root and setpriv is missing: cannot make the store read-only";
    }
    prefix = "--reuid=65534 --regid=65534 --clear-groups " + std::string(SURVEY_BINARY) + " ";
  }
  const std::string before = Slurp(store_);
  CliResult r;
  if (prefix.empty()) {
    r = RunSurvey(Ingest("b") + image_, tmp_);
  } else {
    const std::string cmd = "setpriv " + prefix + Ingest("b") + image_ + " >" + tmp_.Path("o.txt") +
                            " 2>" + tmp_.Path("e.txt");
    const int status = std::system(cmd.c_str());
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.err = Slurp(tmp_.Path("e.txt"));
  }
  EXPECT_EQ(r.exit_code, 5) << r.err;
  ExpectOneErrorLine(r, "read-only");
  EXPECT_TRUE(Slurp(store_) == before);
  store::Store st(store_, store::OpenMode::kReadOnly);
  EXPECT_EQ(st.Surveys().size(), 1u);
}

TEST_F(IngestCliBadInput, NewerSchemaExitsFour) {
  // Raise the project's schema version past this software's.
  {
    GDALAllRegister();
    GDALDataset* ds = static_cast<GDALDataset*>(
        GDALOpenEx(store_.c_str(), GDAL_OF_VECTOR | GDAL_OF_UPDATE, nullptr, nullptr, nullptr));
    ASSERT_NE(ds, nullptr);
    ds->ExecuteSQL("UPDATE survey_schema SET version = version + 100", nullptr, nullptr);
    GDALClose(ds);
  }
  ASSERT_FALSE(std::filesystem::exists(store_ + "-wal"));
  ExpectRefused(Ingest("b") + image_, 4, "is newer than this survey software supports", store_);
  // The other verbs refuse it the same way.
  const CliResult r = RunSurvey("info --db " + store_, tmp_);
  EXPECT_EQ(r.exit_code, 4);
  ExpectOneErrorLine(r, "newer");
}

}  // namespace
}  // namespace survey::testing

namespace survey::testing {
namespace {

// A folder holding a `*.tif` that is not a raster: the ingest fails naming
// the file (it used to skip it silently and mark the survey complete);
// with --skip-unreadable it goes on, says so on stderr and records the skip
// in the survey's parameters.
TEST_F(IngestCliBadInput, FolderWithAnUnreadableTifFailsUnlessSkipped) {
  const std::string folder = tmp_.Path("folder");
  std::filesystem::create_directories(folder);
  std::filesystem::copy_file(image_, folder + "/a.tif");
  {
    std::ofstream bad(folder + "/b.tif");
    bad << "not a raster\n";
  }
  {
    std::ofstream notes(folder + "/notes.txt");  // not a raster by name: ignored
    notes << "notes\n";
  }
  ExpectRefused(Ingest("f") + folder, 3, "b.tif", store_);
  CliResult r = RunSurvey(Ingest("f") + "--skip-unreadable " + folder, tmp_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("b.tif"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("skipped"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("notes.txt"), std::string::npos) << r.err;
  r = RunSurvey("info --db " + store_, tmp_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("\"skipped_unreadable\":[\"" + folder + "/b.tif\"]"), std::string::npos)
      << r.out;
}

}  // namespace
}  // namespace survey::testing
