// survey diff: structural change between two surveys (diff/diff.h).
#pragma once

#include <CLI/CLI.hpp>

#include <string>

#include "survey/diff/change_map.h"
#include "survey/diff/diff.h"

namespace survey::tools {

struct DiffCommandOptions {
  std::string db;                      // one store holding both surveys, or
  std::string from_db, to_db;          // two store files
  std::string from_survey, to_survey;  // names; "" = the store's only survey
  std::string output;                  // changes GeoJSON
  std::string summary;                 // summary JSON file
  bool json = false;                   // summary JSON on stdout
  std::string map;                     // change map PNG
  diff::ChangeMapOptions map_options;
  bool write_layer = false;  // change layers into --db, or into --to-db
  bool overwrite = false;
  bool quiet = false;
  bool no_rotation = false;
  diff::DiffOptions diff;
  void Check() const;  // throws OptionError
};
CLI::App* AddDiffCommand(CLI::App& app, DiffCommandOptions* options);
int RunDiff(const DiffCommandOptions& options);

}  // namespace survey::tools
