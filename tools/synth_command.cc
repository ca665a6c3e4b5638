// survey synth: writes a synthetic georeferenced suburb with exact truth.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "survey/sim/scene.h"
#include "survey/sim/world.h"
#include "survey/util/error.h"

#include "commands.h"

namespace survey::tools {
namespace {

std::string Trim(const std::string& s) {
  const size_t b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t\r") + 1 - b);
}

// Applies a recipe: each `key = value` line (TOML's flat subset: comments
// after '#', blank lines, quoted or bare values) sets the flag --key of
// `sub`, unless that flag was given on the command line. Throws InputError
// for a missing or unreadable file, OptionError naming the file and line
// for an unknown key, a line that is not `key = value`, or a bad value.
void ApplyRecipe(CLI::App* sub, const std::string& recipe) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(recipe, ec)) {
    throw InputError(StrCat(recipe, ": no such recipe file"));
  }
  std::ifstream in(recipe);
  if (!in) throw InputError(StrCat(recipe, ": cannot read the recipe"));
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    const std::string where = StrCat(recipe, ":", number, ": ");
    std::string text = line;
    if (const size_t hash = text.find('#'); hash != std::string::npos) text.resize(hash);
    text = Trim(text);
    if (text.empty()) continue;
    const size_t eq = text.find('=');
    if (eq == std::string::npos || Trim(text.substr(0, eq)).empty() ||
        Trim(text.substr(eq + 1)).empty()) {
      throw OptionError(StrCat(where, "expected key = value, got '", text, "'"));
    }
    const std::string key = Trim(text.substr(0, eq));
    std::string value = Trim(text.substr(eq + 1));
    if (value.size() >= 2 && (value.front() == '"' || value.front() == '\'') &&
        value.back() == value.front()) {
      value = value.substr(1, value.size() - 2);
    }
    CLI::Option* option = sub->get_option_no_throw("--" + key);
    if (option == nullptr || key == "out" || key == "recipe" || key == "help") {
      throw OptionError(StrCat(where,
                               "unknown key '",
                               key,
                               "' (a recipe sets the flags of "
                               "`survey synth --help` but --out and --recipe, without dashes)"));
    }
    if (option->count() > 0) continue;  // the command line wins
    try {
      option->add_result(value);
      option->run_callback();
    } catch (const CLI::Error& e) {
      throw OptionError(StrCat(where, "bad value for ", key, ": ", e.what()));
    }
  }
}

}  // namespace

CLI::App* AddSynthCommand(CLI::App& app, SynthOptions* o) {
  CLI::App* sub = app.add_subcommand(
      "synth",
      "Generate a synthetic georeferenced suburb (several imagery years) with exact truth:\n"
      "  <year>.tif (RGB GeoTIFF), <year>_labels.tif (label codes, see `survey classify\n"
      "  --help`), <year>_roads.geojson, <year>_junctions.geojson, scene.json");
  sub->add_option("--recipe",
                  o->recipe,
                  "Read options from a recipe (e.g. samples/suburb/scene.toml): one `key = value` "
                  "line per flag, the flag's name without dashes; flags given override it");
  sub->add_option("--out,-o", o->out_dir, "Output folder (created)")->required();
  sub->add_option("--seed", o->scene.seed, "Random seed; same seed, same scene")
      ->capture_default_str();
  sub->add_option("--years", o->scene.years, "Number of imagery years [1, 8]")
      ->capture_default_str();
  sub->add_option("--gsd", o->scene.gsd_m, "Ground sampling distance, metres per pixel [0.3, 1]")
      ->capture_default_str();
  sub->add_option("--width-m", o->scene.width_m, "Scene width, metres")->capture_default_str();
  sub->add_option("--height-m", o->scene.height_m, "Scene height, metres")->capture_default_str();
  sub->add_option("--epsg", o->scene.epsg, "Projected CRS (EPSG code, metres)")
      ->capture_default_str();
  sub->add_option(
         "--origin-easting", o->scene.origin_easting_m, "Map x of the top-left corner, metres")
      ->capture_default_str();
  sub->add_option(
         "--origin-northing", o->scene.origin_northing_m, "Map y of the top-left corner, metres")
      ->capture_default_str();
  sub->add_option("--misregistration-m",
                  o->scene.misregistration_m,
                  "Largest global shift of later years, metres")
      ->capture_default_str();
  sub->add_option("--later-shift-east-m",
                  o->scene.later_shift_east_m,
                  "Exact misregistration of later years instead: shift east, metres [-10, 10]")
      ->capture_default_str();
  sub->add_option(
         "--later-shift-north-m", o->scene.later_shift_north_m, "... shift north, metres [-10, 10]")
      ->capture_default_str();
  sub->add_option("--later-rotation-deg",
                  o->scene.later_rotation_deg,
                  "... then a rotation about the scene centre, degrees counter-clockwise [-2, 2]")
      ->capture_default_str();
  sub->add_option("--later-nodata-m",
                  o->scene.later_nodata_m,
                  "A nodata square of this side (metres, [40, 200]; 0 none) in later years, over\n"
                  "an unchanged junction; changes_<older>_<newer>.geojson holds the truth changes")
      ->capture_default_str();
  sub->add_flag("--later-reroute",
                o->scene.later_reroute,
                "Later years: one grid street re-routed around a 20 m detour");
  sub->add_flag("--later-branch",
                o->scene.later_branch,
                "Later years: a T junction gains a fourth branch (a 40 m dead-end street)");
  sub->add_option(
         "--later-cloud-m",
         o->scene.later_cloud_m,
         "A cloud square of this side (metres, [40, 200]; 0 none) in later years, over an\n"
         "unchanged junction: valid white pixels, truth labels nodata")
      ->capture_default_str();
  sub->add_option("--world",
                  o->world,
                  "\"town\": a flight-sized world, the suburb with a large lake and a forest\n"
                  "  carved out (world.geojson gives their outlines); its default size is\n"
                  "  3000 m x 2000 m (6000 x 4000 px at 0.5 m)")
      ->check(CLI::IsMember({"town"}));
  // After the flags are parsed, so the command line wins over the recipe.
  sub->parse_complete_callback([sub, o] {
    if (!o->recipe.empty()) ApplyRecipe(sub, o->recipe);
  });
  return sub;
}

int RunSynth(const SynthOptions& o) {
  sim::SceneOptions options = o.scene;
  if (!o.world.empty()) {
    // The world's own size unless --width-m/--height-m changed it.
    const sim::SceneOptions plain, world = sim::FlightWorldOptions();
    if (options.width_m == plain.width_m) options.width_m = world.width_m;
    if (options.height_m == plain.height_m) options.height_m = world.height_m;
  }
  options.Check();
  const auto t0 = std::chrono::steady_clock::now();
  sim::Scene scene;
  if (o.world.empty()) {
    scene = sim::GenerateScene(options);
    sim::WriteScene(scene, o.out_dir);
  } else {
    sim::FlightWorld world = sim::GenerateFlightWorld(options);
    sim::WriteFlightWorld(world, o.out_dir);
    scene = std::move(world.scene);
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  for (const auto& e : scene.epochs) {
    std::fprintf(stderr,
                 "synth: %s (%s): %dx%d px, %zu roads, %zu junctions, shift (%.2f, %.2f) m\n",
                 e.name.c_str(),
                 e.date.c_str(),
                 e.image.cols,
                 e.image.rows,
                 e.roads.size(),
                 e.junctions.size(),
                 e.shift_x_m,
                 e.shift_y_m);
  }
  std::fprintf(stderr, "synth: wrote %s in %.1f s\n", o.out_dir.c_str(), s);
  return 0;
}

}  // namespace survey::tools
