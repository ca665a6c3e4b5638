// Strict reading of the flight module's JSON files (plans, cameras, recording
// metadata) over GDAL's CPLJSONDocument: every field is looked up by name,
// typed, range-checked by the caller, and any field left unread is an error.
// Every failure is an InputError of one line naming the file and the field
// path (e.g. `plan.json: field "waypoints[2].lon": not a number`).
#pragma once

#include <cpl_json.h>

#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace survey::flight::internal {

class JsonFields {
 public:
  // Parses `text` (the contents of `file`, named in messages). Throws
  // InputError unless it is a JSON object.
  static JsonFields Parse(const std::string& text, const std::string& file);
  // Reads and parses a file. Throws InputError if it cannot be read.
  static JsonFields Load(const std::string& path);

  // A child object (`path` is its field path for messages).
  JsonFields(const CPLJSONObject& object, std::string file, std::string path);

  bool Has(const std::string& key) const;
  double Number(const std::string& key);
  std::optional<double> OptionalNumber(const std::string& key);
  // An integer-valued number (JSON integer, or a double equal to one).
  int64_t Integer(const std::string& key);
  std::string String(const std::string& key);
  std::optional<std::string> OptionalString(const std::string& key);
  bool IsObject(const std::string& key) const;
  JsonFields Object(const std::string& key);
  // An array of exactly `size` numbers (size < 0: any length).
  std::vector<double> Numbers(const std::string& key, int size);
  // An array of objects.
  std::vector<JsonFields> Objects(const std::string& key);

  // Throws InputError naming the first field that was not read.
  void CheckNoUnknownFields() const;
  // Throws InputError `<file>: field "<path.key>": <reason>`.
  [[noreturn]] void Fail(const std::string& key, const std::string& reason) const;

  const std::string& file() const { return file_; }

 private:
  CPLJSONObject Get(const std::string& key);
  std::string FieldPath(const std::string& key) const;

  std::shared_ptr<CPLJSONDocument> document_;  // keeps the tree alive
  CPLJSONObject object_;
  std::string file_;
  std::string path_;
  std::set<std::string> read_;
};

}  // namespace survey::flight::internal

#include "survey/geo/camera.h"

namespace survey::flight::internal {

// A camera object: width_px, height_px and either fx_px, fy_px, cx_px, cy_px
// or hfov_deg; optional "mount" ("nadir"). Checks it (PinholeCamera::Check)
// and throws InputError naming the file and the field.
geo::PinholeCamera CameraFromJson(JsonFields& fields);

}  // namespace survey::flight::internal
