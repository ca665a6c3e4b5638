// survey info: JSON summary of a feature store.
#include <cstdio>

#include "survey/store/json.h"

#include "commands.h"

namespace survey::tools {

CLI::App* AddInfoCommand(CLI::App& app, InfoOptions* o) {
  CLI::App* sub = app.add_subcommand(
      "info",
      "Print a JSON summary of a feature store: schema version, feature counts and extent,\n"
      "and per survey its record (with every extraction parameter it was ingested with),\n"
      "counts, tiles, alignment to the earlier surveys and how many of its intersections\n"
      "continue a lineage.");
  sub->add_option("--db", o->db, "Feature store")->required();
  return sub;
}

int RunInfo(const InfoOptions& o) {
  const store::Store store(o.db, store::OpenMode::kReadOnly);
  std::printf("%s", store::InfoJson(store).c_str());
  return 0;
}

}  // namespace survey::tools
