// `transray gen-scene`: writes the scenes the project ships (sw/scene/generators.cpp).
// Deterministic; a file is written to a temporary and renamed into place.
#include <cstdint>
#include <filesystem>
#include <iostream>
#include <stdexcept>
#include <string>

#include <CLI/CLI.hpp>

#include "command.h"
#include "scene/generators.h"
#include "scene/nff_writer.h"

namespace {

namespace sc = transray::scene;

int run_gen_scene(int argc, char** argv) {
  CLI::App app{"Write one of the project's generated NFF scenes (to stdout, or --out FILE), "
               "or all shipped scenes into a folder (--all DIR)."};
  app.name(argv[0]);
  std::string kind, out, all_dir;
  int level = 3, resolution = 0, primitives = 24;
  std::uint64_t seed = 1;
  double scale = 1;
  bool list = false;
  std::string kinds;
  for (const std::string& k : sc::generated_scene_kinds()) kinds += (kinds.empty() ? "" : ", ") + k;
  app.add_option("kind", kind, "scene kind: " + kinds);
  auto* level_opt = app.add_option("--level", level, "flake: recursion depth 0..6 (default 3)");
  auto* resolution_opt =
      app.add_option("--resolution", resolution, "image width = height written in the file (default: the scene's)");
  auto* seed_opt = app.add_option("--seed", seed, "random: which scene (default 1)");
  auto* primitives_opt =
      app.add_option("--primitives", primitives, "random: number of primitives 1..100000 (default 24)");
  auto* scale_opt = app.add_option("--scale", scale, "random: every coordinate times this, 1e-6..1e6 (default 1)");
  app.add_option("-o,--out", out, "output file (default stdout)");
  app.add_option("--all", all_dir, "write every shipped scene (scenes/*.nff) into this folder");
  app.add_flag("--list", list, "list scene kinds and the shipped files");
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;
  }
  try {
    if (list) {
      for (const std::string& k : sc::generated_scene_kinds())
        std::cout << k << std::string(13 - std::min<std::size_t>(12, k.size()), ' ')
                  << sc::generated_scene_summary(k) << "\n";
      std::cout << "\nshipped (transray gen-scene --all scenes):\n";
      for (const auto& s : sc::shipped_scenes()) std::cout << "  " << s.file << "  (" << s.kind << ")\n";
      return 0;
    }
    if (!all_dir.empty()) {
      if (!kind.empty() || !out.empty() || level_opt->count() || resolution_opt->count() || seed_opt->count() ||
          primitives_opt->count() || scale_opt->count()) {
        std::cerr << argv[0] << ": --all writes the shipped set and takes no kind or other options\n";
        return 2;
      }
      if (!std::filesystem::is_directory(all_dir)) {
        std::cerr << argv[0] << ": --all " << all_dir << ": not a directory\n";
        return 2;
      }
      for (const auto& s : sc::shipped_scenes()) {
        const std::string path = (std::filesystem::path(all_dir) / s.file).string();
        sc::write_file_atomically(path, sc::generated_scene_text(s.kind, s.options));
        std::cerr << "wrote " << path << "\n";
      }
      return 0;
    }
    if (kind.empty()) {
      std::cerr << argv[0] << ": a scene kind is required (" << kinds << "), or --all DIR, or --list\n";
      return 2;
    }
    if (level_opt->count() && kind != "flake") {
      std::cerr << argv[0] << ": --level applies to flake only\n";
      return 2;
    }
    if ((seed_opt->count() || primitives_opt->count() || scale_opt->count()) && kind != "random") {
      std::cerr << argv[0] << ": --seed, --primitives and --scale apply to random only\n";
      return 2;
    }
    sc::GenOptions opt;
    opt.level = level;
    opt.resolution = resolution;
    opt.seed = seed;
    opt.primitives = primitives;
    opt.scale = scale;
    if (resolution_opt->count() && resolution < 1) {  // 0 is "the scene's" only when not given
      std::cerr << argv[0] << ": --resolution must be >= 1\n";
      return 2;
    }
    const std::string text = sc::generated_scene_text(kind, opt);  // validates kind and options
    if (out.empty()) {
      std::cout << text;
      std::cout.flush();
      return std::cout ? 0 : 1;
    }
    sc::write_file_atomically(out, text);
    return 0;
  } catch (const std::invalid_argument& e) {
    std::cerr << argv[0] << ": " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << argv[0] << ": " << e.what() << "\n";
    return 1;
  }
}

const transray::app::RegisterCommand reg{"gen-scene", "write the project's generated NFF scenes",
                                         &run_gen_scene};
}  // namespace
