#include "sql_functions.h"

#include <string>

#include "geometry_blob.h"

namespace survey::store::internal {
namespace {

enum class Part { kIsEmpty, kMinX, kMaxX, kMinY, kMaxY };

void EnvelopeFunction(sqlite3_context* context, int /*argc*/, sqlite3_value** argv) {
  if (sqlite3_value_type(argv[0]) == SQLITE_NULL) {
    sqlite3_result_null(context);
    return;
  }
  const auto* data = static_cast<const uint8_t*>(sqlite3_value_blob(argv[0]));
  const auto size = static_cast<size_t>(sqlite3_value_bytes(argv[0]));
  Envelope envelope;
  if (!BlobEnvelope(data, size, &envelope)) {
    sqlite3_result_error(context, "not a GeoPackage geometry blob", -1);
    return;
  }
  const Part part = *static_cast<const Part*>(sqlite3_user_data(context));
  if (part == Part::kIsEmpty) {
    sqlite3_result_int(context, envelope.empty ? 1 : 0);
    return;
  }
  if (envelope.empty) {
    sqlite3_result_null(context);
    return;
  }
  switch (part) {
    case Part::kMinX:
      sqlite3_result_double(context, envelope.min_x);
      break;
    case Part::kMaxX:
      sqlite3_result_double(context, envelope.max_x);
      break;
    case Part::kMinY:
      sqlite3_result_double(context, envelope.min_y);
      break;
    default:
      sqlite3_result_double(context, envelope.max_y);
      break;
  }
}

void BoxMayTouchFunction(sqlite3_context* context, int /*argc*/, sqlite3_value** argv) {
  const auto* filter =
      static_cast<const BoxFilter*>(sqlite3_value_pointer(argv[0], kBoxFilterPointerType));
  if (filter == nullptr) {
    sqlite3_result_error(context, "survey_box_may_touch: no region bound", -1);
    return;
  }
  const bool touch = filter->MayTouch(sqlite3_value_double(argv[1]),
                                      sqlite3_value_double(argv[2]),
                                      sqlite3_value_double(argv[3]),
                                      sqlite3_value_double(argv[4]));
  sqlite3_result_int(context, touch ? 1 : 0);
}

}  // namespace

int RegisterQueryFunctions(sqlite3* db) {
  return sqlite3_create_function_v2(db,
                                    "survey_box_may_touch",
                                    5,
                                    SQLITE_UTF8 | SQLITE_DIRECTONLY,
                                    nullptr,
                                    BoxMayTouchFunction,
                                    nullptr,
                                    nullptr,
                                    nullptr);
}

int RegisterGeoPackageFunctions(sqlite3* db) {
  struct Function {
    const char* name;
    Part part;
  };
  static const Function kFunctions[] = {{"ST_IsEmpty", Part::kIsEmpty},
                                        {"ST_MinX", Part::kMinX},
                                        {"ST_MaxX", Part::kMaxX},
                                        {"ST_MinY", Part::kMinY},
                                        {"ST_MaxY", Part::kMaxY}};
  for (const Function& f : kFunctions) {
    const int rc = sqlite3_create_function_v2(db,
                                              f.name,
                                              1,
                                              SQLITE_UTF8 | SQLITE_DETERMINISTIC | SQLITE_INNOCUOUS,
                                              const_cast<Part*>(&f.part),
                                              EnvelopeFunction,
                                              nullptr,
                                              nullptr,
                                              nullptr);
    if (rc != SQLITE_OK) return rc;
  }
  return SQLITE_OK;
}

}  // namespace survey::store::internal
