// Opening stores: schema versions and migration, foreign and corrupted
// files, read-only files.
#include <gdal.h>
#include <gtest/gtest.h>
#include <ogrsf_frmts.h>
#include <pwd.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>

#include "survey/store/schema.h"
#include "survey/store/store.h"
#include "survey/util/error.h"

#include "store/store_support.h"
#include "test_support.h"

namespace survey::store {
namespace {

template <typename E>
std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const E& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected an exception of the right kind";
  return "";
}

std::string Bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

void Overwrite(const std::string& path, std::streamoff offset, const std::string& bytes) {
  std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
  f.seekp(offset);
  f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

std::string WriteStore(const testing::TempDir& tmp, const std::string& name) {
  const std::string path = tmp.Path(name);
  Store store(path, OpenMode::kCreate);
  const SurveyId s = store.CreateSurvey(testing::SampleSurvey("a"));
  store.WriteTile(s, "t", testing::RandomIntersections(200, 10.0, 50.0, 500.0, 1), {});
  return path;
}

TEST(Schema, MigrationsAreInSequenceAndCompiledIn) {
  const std::vector<Migration>& m = Migrations();
  ASSERT_GE(m.size(), 2u);
  for (size_t k = 0; k < m.size(); ++k) EXPECT_EQ(m[k].version, static_cast<int>(k) + 1);
  EXPECT_EQ(m[0].name, "0001_init.sql");
  EXPECT_NE(m[0].sql.find("CREATE TABLE gpkg_contents"), std::string::npos);
  EXPECT_EQ(CurrentSchemaVersion(), m.back().version);
}

TEST(Schema, NewStoreHasTheCurrentVersion) {
  testing::TempDir tmp;
  const std::string path = WriteStore(tmp, "s.gpkg");
  EXPECT_EQ(testing::QuerySql(path, "SELECT version FROM survey_schema"),
            std::to_string(CurrentSchemaVersion()));
  EXPECT_EQ(Store(path, OpenMode::kReadOnly).schema_version(), CurrentSchemaVersion());
  EXPECT_EQ(testing::QuerySql(path, "PRAGMA journal_mode"), "wal");
}

TEST(Schema, NewerVersionRefused) {
  testing::TempDir tmp;
  const std::string path = WriteStore(tmp, "s.gpkg");
  const int newer = CurrentSchemaVersion() + 1;
  testing::ExecSql(path, "UPDATE survey_schema SET version = " + std::to_string(newer));
  for (OpenMode mode : {OpenMode::kReadOnly, OpenMode::kReadWrite, OpenMode::kCreate}) {
    const std::string message = ErrorOf<IncompatibleError>([&] { Store s(path, mode); });
    EXPECT_NE(message.find("store schema version " + std::to_string(newer) +
                           " is newer than this survey software supports"),
              std::string::npos)
        << message;
    EXPECT_EQ(message.find('\n'), std::string::npos);
  }
  EXPECT_EQ(testing::QuerySql(path, "SELECT version FROM survey_schema"), std::to_string(newer));
}

TEST(Schema, VersionOneStoreMigrated) {
  // A store exactly as schema 0001 made it, with a survey in it.
  testing::TempDir tmp;
  const std::string path = tmp.Path("v1.gpkg");
  testing::ExecSql(path, "BEGIN; " + Migrations()[0].sql + "; COMMIT;");
  testing::ExecSql(path,
                   "INSERT INTO surveys (name, acquisition_date) VALUES ('old', '2009-01-01')");
  ASSERT_EQ(testing::QuerySql(path, "SELECT version FROM survey_schema"), "1");
  {
    const std::string message =
        ErrorOf<IncompatibleError>([&] { Store s(path, OpenMode::kReadOnly); });
    EXPECT_NE(message.find("is older than"), std::string::npos) << message;
  }
  {
    Store store(path, OpenMode::kReadWrite);
    EXPECT_EQ(store.schema_version(), CurrentSchemaVersion());
    const std::optional<SurveyRecord> old = store.FindSurvey("old");
    ASSERT_TRUE(old);
    store.WriteTile(old->id, "t", {testing::SampleIntersection(10.0, 50.0)}, {});
    EXPECT_TRUE(store.CheckIntegrity().empty());
  }
  EXPECT_EQ(testing::QuerySql(path, "SELECT version FROM survey_schema"),
            std::to_string(CurrentSchemaVersion()));
  EXPECT_EQ(testing::QuerySql(path,
                              "SELECT COUNT(*) FROM sqlite_master WHERE name IN "
                              "('intersections_lineage', 'roads_lineage')"),
            "2");
  EXPECT_EQ(Store(path, OpenMode::kReadOnly).Intersections(1).size(), 1u);
  // 0004: the intersections' labels are placed around the point, all shown.
  const std::string qml = testing::QuerySql(
      path, "SELECT styleQML FROM layer_styles WHERE f_table_name = 'intersections'");
  EXPECT_NE(qml.find("<placement placement=\"0\" dist=\"1\"/>"), std::string::npos) << qml;
  EXPECT_NE(qml.find("displayAll=\"1\""), std::string::npos) << qml;
  EXPECT_EQ(qml.find("placement=\"1\""), std::string::npos) << qml;
}

TEST(Open, ImmutableReadsACleanlyClosedStore) {
  testing::TempDir tmp;
  // URI-reserved characters in the name must survive the file: URI.
  const std::string path = WriteStore(tmp, "odd?name#100%.gpkg");
  const Store store(path, OpenMode::kImmutable);
  EXPECT_TRUE(store.read_only());
  EXPECT_EQ(store.Intersections(1).size(), 200u);
  EXPECT_TRUE(store.CheckIntegrity().empty());
}

TEST(Open, MissingFile) {
  testing::TempDir tmp;
  const std::string path = tmp.Path("none.gpkg");
  for (OpenMode mode : {OpenMode::kReadOnly, OpenMode::kReadWrite}) {
    const std::string message = ErrorOf<InputError>([&] { Store s(path, mode); });
    EXPECT_NE(message.find("no such store"), std::string::npos) << message;
  }
  EXPECT_FALSE(std::filesystem::exists(path));
}

TEST(Open, NotAGeoPackageRefusedAndLeftAlone) {
  testing::TempDir tmp;
  const std::string text = tmp.Path("notes.gpkg");
  std::ofstream(text) << "these are not the bytes of a database, but there are enough of them "
                         "to fill SQLite's 100-byte header and then some more to be sure.\n";
  const std::string plain = tmp.Path("plain.sqlite");
  testing::ExecSql(plain, "CREATE TABLE t (x); INSERT INTO t VALUES (1);");
  const std::string empty = tmp.Path("empty.gpkg");
  std::ofstream{empty};
  struct Case {
    std::string path, fragment;
  };
  for (const Case& c : {Case{text, "file is not a database"},
                        Case{plain, "not a GeoPackage"},
                        Case{empty, "empty file, not a survey store"}}) {
    const std::string before = Bytes(c.path);
    for (OpenMode mode : {OpenMode::kReadOnly, OpenMode::kReadWrite}) {
      const std::string message = ErrorOf<InputError>([&] { Store s(c.path, mode); });
      EXPECT_NE(message.find(c.fragment), std::string::npos) << message;
    }
    if (c.path != empty) {
      EXPECT_THROW(Store(c.path, OpenMode::kCreate), InputError);
    }
    EXPECT_EQ(Bytes(c.path), before) << c.path;
  }
  // An empty file is what kCreate may turn into a store.
  EXPECT_EQ(Store(empty, OpenMode::kCreate).schema_version(), CurrentSchemaVersion());
}

TEST(Open, GeoPackageOfAnotherApplicationRefused) {
  testing::TempDir tmp;
  const std::string path = tmp.Path("other.gpkg");
  {
    GDALDriver* driver = GetGDALDriverManager()->GetDriverByName("GPKG");
    ASSERT_NE(driver, nullptr);
    std::unique_ptr<GDALDataset> ds(driver->Create(path.c_str(), 0, 0, 0, GDT_Unknown, nullptr));
    ASSERT_TRUE(ds);
    ASSERT_NE(ds->CreateLayer("points", nullptr, wkbPoint, nullptr), nullptr);
  }
  const std::string message = ErrorOf<InputError>([&] { Store s(path, OpenMode::kReadWrite); });
  EXPECT_NE(message.find("a GeoPackage but not a survey store"), std::string::npos) << message;
}

TEST(Open, CorruptedStoreRefused) {
  testing::TempDir tmp;
  const std::string header = WriteStore(tmp, "header.gpkg");
  Overwrite(header, 0, std::string(16, 'x'));  // the "SQLite format 3" magic
  EXPECT_THROW(Store(header, OpenMode::kReadOnly), InputError);

  const std::string schema = WriteStore(tmp, "schema.gpkg");
  Overwrite(schema, 100, std::string(3000, '\x5a'));  // page 1: sqlite_master
  const std::string message = ErrorOf<InputError>([&] { Store s(schema, OpenMode::kReadWrite); });
  EXPECT_NE(message.find("malformed"), std::string::npos) << message;
}

TEST(Open, CorruptedPagesReportedByCheckAndQueries) {
  testing::TempDir tmp;
  const std::string path = WriteStore(tmp, "s.gpkg");
  const std::streamoff size = static_cast<std::streamoff>(std::filesystem::file_size(path));
  Overwrite(path, size - 3 * 4096, std::string(2 * 4096, '\x7f'));
  Store store(path, OpenMode::kReadOnly);
  bool reported = false;
  try {
    reported = !store.CheckIntegrity().empty();
  } catch (const InputError&) {
    reported = true;
  }
  EXPECT_TRUE(reported);
}

// Runs `f` in a child process as the unprivileged user nobody (root ignores
// file permissions); returns the child's exit code.
int AsNobody(const std::function<int()>& f) {
  const passwd* nobody = getpwnam("nobody");
  if (nobody == nullptr) return -1;
  const pid_t pid = fork();
  if (pid == 0) {
    int code = 99;
    if (setgid(nobody->pw_gid) == 0 && setuid(nobody->pw_uid) == 0) code = f();
    _exit(code);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(Open, ReadOnlyFileRefusedForWriting) {
  testing::TempDir tmp;
  const std::string path = WriteStore(tmp, "s.gpkg");
  std::filesystem::permissions(path,
                               std::filesystem::perms::owner_read |
                                   std::filesystem::perms::group_read |
                                   std::filesystem::perms::others_read);
  const std::string before = Bytes(path);
  // 0: OutputError naming the cause; 1: opened; 2: another error.
  auto open_for_writing = [&]() -> int {
    try {
      Store store(path, OpenMode::kReadWrite);
      return 1;
    } catch (const OutputError& e) {
      return std::string(e.what()).find("the store is read-only") != std::string::npos ? 0 : 2;
    } catch (...) {
      return 2;
    }
  };
  if (geteuid() == 0) {
    EXPECT_EQ(AsNobody(open_for_writing), 0);
  } else {
    EXPECT_EQ(open_for_writing(), 0);
  }
  EXPECT_EQ(Bytes(path), before);
}

}  // namespace
}  // namespace survey::store
