#include "survey/store/schema.h"

#include <cstdlib>

#include "survey/util/error.h"

#include "schema_files.h"

namespace survey::store {

const std::vector<Migration>& Migrations() {
  static const std::vector<Migration> migrations = [] {
    std::vector<Migration> list;
    for (const internal::SchemaFile& file : internal::SchemaFiles()) {
      Migration m;
      m.name = file.name;
      m.sql = file.sql;
      m.version = std::atoi(m.name.c_str());
      // Versions are the file names' numbers and must run 1, 2, 3, ...: a
      // gap or a duplicate would silently skip or repeat a migration.
      SURVEY_CHECK(m.version == static_cast<int>(list.size()) + 1)
          << "schema file " << m.name << " out of sequence";
      list.push_back(std::move(m));
    }
    SURVEY_CHECK(!list.empty()) << "no schema files compiled in";
    return list;
  }();
  return migrations;
}

int CurrentSchemaVersion() { return Migrations().back().version; }

}  // namespace survey::store
