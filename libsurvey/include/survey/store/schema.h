// The store's schema versions: schema/NNNN_*.sql, compiled into the library.
// Migration N takes a store from version N-1 to N (0001 creates the store);
// Store applies the missing ones in one IMMEDIATE transaction on open.
#pragma once

#include <string>
#include <vector>

namespace survey::store {

struct Migration {
  int version = 0;   // N, from the file name
  std::string name;  // e.g. "0002_lineage_indexes.sql"
  std::string sql;
};

// All migrations in version order (1, 2, ...).
const std::vector<Migration>& Migrations();
// The version this software writes: Migrations().back().version.
int CurrentSchemaVersion();

}  // namespace survey::store
