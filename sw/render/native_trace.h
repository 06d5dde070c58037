#pragma once
// Internal to the native renderer: preprocess + trace for one real type (instantiated in
// native_trace_float.cpp and native_trace_double.cpp, so the two compile in parallel).
#include "render/native_renderer.h"

namespace transray::render::detail {

template <class R>
void render_native_typed(const scene::Scene& scene, const RenderSettings& settings, Film& film,
                         RenderReport& report);

extern template void render_native_typed<float>(const scene::Scene&, const RenderSettings&, Film&,
                                                RenderReport&);
extern template void render_native_typed<double>(const scene::Scene&, const RenderSettings&, Film&,
                                                 RenderReport&);

}  // namespace transray::render::detail
