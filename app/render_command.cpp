// `transray render SCENE ...`: the native reference renderer (and, once the platform
// exists, the simulated machine behind --arch).  Exit 0 on success, 2 for a bad scene or
// command line (message on stderr, nothing written), 1 when an output cannot be written.
#include <cstdio>
#include <iostream>
#include <new>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "command.h"
#include "platform/render_machine.h"
#include "render/native_renderer.h"
#include "render/output.h"
#include "render/settings.h"
#include "scene/nff_reader.h"

namespace {

int render_command(int argc, char** argv) {
  using namespace transray;
  CLI::App app{"Render an NFF scene (native reference renderer)", argv[0]};
  render::RenderSettings settings;
  render::add_render_options(app, settings);
  hw::platform::MachineOptions machine;  // --arch and its overrides (hw/platform)
  hw::platform::add_machine_options(app, machine);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }
  if (machine.arch.empty() || settings.native) {
    const std::string only = hw::platform::machine_only_option(app, machine);
    if (!only.empty()) {
      std::cerr << "transray render: " << only << " is an option of the simulated machine, but this render is native ("
                << (settings.native ? "--native" : "no --arch FILE") << ")\n";
      return 2;
    }
  }
  scene::Scene sc;
  try {
    sc = scene::read_nff_file(settings.scene_path);
    render::resolve(settings, sc);
  } catch (const scene::NffError& e) {
    std::cerr << e.what() << "\n";
    return 2;
  } catch (const std::invalid_argument& e) {
    std::cerr << "transray render: " << settings.scene_path << ": " << e.what() << "\n";
    return 2;
  }
  if (!machine.arch.empty() && !settings.native) return hw::platform::render_on_machine(sc, settings, machine);
  render::RenderResult result{render::Film(render::FilmLayout{}), {}};
  try {
    result = render::render_native(sc, settings);
  } catch (const std::invalid_argument& e) {
    std::cerr << "transray render: " << settings.scene_path << ": " << e.what() << "\n";
    return 2;
  }
  try {
    const auto& l = result.film.layout();
    render::write_image_and_stats(settings.out_path, l.width, l.height, result.film.resolve_rgb8(), settings.stats_path,
                                  settings.stats_path.empty() ? nlohmann::json() : render::stats_json(settings, result.report));
  } catch (const std::exception& e) {
    std::cerr << "transray render: " << e.what() << "\n";
    return 1;
  }
  const auto& r = result.report;
  std::printf("%s: %dx%d %s, %llu rays (%llu eye, %llu shadow, %llu reflected, %llu refracted), "
              "preprocess %.3f s, trace %.3f s (cpu %.3f s) -> %s%s%s\n",
              settings.scene_path.c_str(), r.layout.width, r.layout.height,
              render::precision_name(settings.precision),
              static_cast<unsigned long long>(r.stats.total_rays()),
              static_cast<unsigned long long>(r.stats.eye), static_cast<unsigned long long>(r.stats.shadow),
              static_cast<unsigned long long>(r.stats.reflected),
              static_cast<unsigned long long>(r.stats.refracted), r.preprocess_seconds, r.trace_seconds, r.trace_cpu_seconds,
              settings.out_path.c_str(), settings.stats_path.empty() ? "" : ", ",
              settings.stats_path.c_str());
  return 0;
}

// A frame too large for the host (a 40000x40000 film is 38 GB) ran out of memory as an
// uncaught std::bad_alloc through SystemC's main; said plainly instead, nothing written.
int run_render(int argc, char** argv) {
  try {
    return render_command(argc, argv);
  } catch (const std::bad_alloc&) {
    std::cerr << "transray render: out of host memory (the film takes 24 bytes a pixel, and a simulated machine "
                 "more for each transputer): try a smaller --resolution or --grid\n";
    return 1;
  }
}

const transray::app::RegisterCommand reg{"render", "render an NFF scene to PNG + JSON statistics",
                                         &run_render};
}  // namespace
