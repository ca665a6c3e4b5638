// survey: road-feature map databases from georeferenced imagery.
// main() only dispatches to the verbs (commands.h) and maps errors to exit
// codes (survey/util/error.h).
#include <CLI/CLI.hpp>

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <functional>
#include <iostream>

#include "survey/raster/diagnostics.h"
#include "survey/util/error.h"
#include "survey/util/process.h"

#include "commands.h"
#include "diff_command.h"
#include "flight_sim_command.h"
#include "navigate_command.h"
#include "ship_command.h"

int main(int argc, char** argv) {
  using namespace survey::tools;
  survey::KeepLargeBuffersInTheHeap();  // process-wide: belongs to main, not the library
  // GDAL, PROJ and OpenCV say nothing on stderr: each failure is the one
  // "survey: error:" line below (SURVEY_LIBRARY_DIAGNOSTICS=1 shows theirs).
  survey::raster::RouteLibraryDiagnostics(std::getenv("SURVEY_LIBRARY_DIAGNOSTICS")
                                              ? survey::raster::LibraryDiagnostics::kStderr
                                              : survey::raster::LibraryDiagnostics::kQuiet);
  CLI::App app{"survey " SURVEY_VERSION
               ": builds road-feature map databases from georeferenced imagery (ARFEM).\n"
               "Exit codes: 0 ok, 1 internal error, 2 usage error, 3 bad input data,\n"
               "4 incompatible model or store, 5 cannot write output."};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("survey ") + SURVEY_VERSION);

  SynthOptions synth;
  TrainOptions train;
  ClassifyOptions classify;
  ExtractOptions extract;
  EvalOptions eval;
  IngestOptions ingest;
  InfoOptions info;
  QueryOptions query;
  ExportGeoJsonOptions export_geojson;
  MergeOptions merge;
  DiffCommandOptions diff;
  ShipCommandOptions ship;
  VerifyOptions verify;
  NavigateOptions navigate;
  FlyOptions fly;
  FlightSimOptions flight_sim;
  std::vector<std::pair<CLI::App*, std::function<int()>>> verbs = {
      {AddSynthCommand(app, &synth), [&] { return RunSynth(synth); }},
      {AddTrainCommand(app, &train), [&] { return RunTrain(train); }},
      {AddClassifyCommand(app, &classify), [&] { return RunClassify(classify); }},
      {AddExtractCommand(app, &extract), [&] { return RunExtract(extract); }},
      {AddEvalCommand(app, &eval), [&] { return RunEval(eval); }},
      {AddIngestCommand(app, &ingest), [&] { return RunIngest(ingest); }},
      {AddInfoCommand(app, &info), [&] { return RunInfo(info); }},
      {AddQueryCommand(app, &query), [&] { return RunQuery(query); }},
      {AddExportGeoJsonCommand(app, &export_geojson),
       [&] { return RunExportGeoJson(export_geojson); }},
      {AddMergeCommand(app, &merge), [&] { return RunMerge(merge); }},
      {AddDiffCommand(app, &diff), [&] { return RunDiff(diff); }},
      {AddShipCommand(app, &ship), [&] { return RunShip(ship); }},
      {AddVerifyCommand(app, &verify), [&] { return RunVerify(verify); }},
      {AddNavigateCommand(app, &navigate), [&] { return RunNavigate(navigate); }},
      {AddFlyCommand(app, &fly), [&] { return RunFly(fly); }},
      {AddFlightSimCommand(app, &flight_sim), [&] { return RunFlightSim(flight_sim); }},
  };

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "survey: error: %s (see survey --help)\n", e.what());
    return survey::kExitUsage;
  } catch (const survey::Error& e) {  // from a parse callback (synth --recipe)
    std::fprintf(stderr, "survey: error: %s\n", e.what());
    return e.exit_code();
  }
  try {
    for (auto& [sub, run] : verbs) {
      if (sub->parsed()) return run();
    }
  } catch (const survey::Error& e) {
    std::fprintf(stderr, "survey: error: %s\n", e.what());
    return e.exit_code();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "survey: internal error: %s\n", e.what());
    return survey::kExitInternal;
  }
  return survey::kExitUsage;
}
