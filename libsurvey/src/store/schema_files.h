// Internal to store: the text of schema/*.sql, compiled in by CMake
// (libsurvey/CMakeLists.txt generates the definition).
#pragma once

#include <vector>

namespace survey::store::internal {

struct SchemaFile {
  const char* name;  // e.g. "0001_init.sql"
  const char* sql;
};

// In file-name order.
const std::vector<SchemaFile>& SchemaFiles();

}  // namespace survey::store::internal
