#pragma once
// Shared helpers of the renderer tests: render an NFF text or file at a small size.
#include <string>

#include "render/native_renderer.h"
#include "render/settings.h"
#include "scene/nff_reader.h"

namespace transray::tb {

inline render::RenderSettings small_settings(int w, int h, render::Precision p = render::Precision::single_) {
  render::RenderSettings s;
  s.width = w;
  s.height = h;
  s.resolution_given = true;
  s.precision = p;
  return s;
}

inline render::RenderResult render_scene(const scene::Scene& sc, render::RenderSettings s) {
  if (s.scene_path.empty()) s.scene_path = sc.source.empty() ? "test.nff" : sc.source;
  render::resolve(s, sc);
  return render::render_native(sc, s);
}

inline render::RenderResult render_text(const std::string& nff, render::RenderSettings s) {
  return render_scene(scene::read_nff_string(nff, "test.nff"), s);
}

// Linear value of pixel (x, y), channel c.
inline double pixel(const render::RenderResult& r, int x, int y, int c) {
  const auto lin = r.film.resolve_linear();
  return lin[3 * (static_cast<std::size_t>(y) * r.film.layout().width + x) + c];
}

}  // namespace transray::tb
