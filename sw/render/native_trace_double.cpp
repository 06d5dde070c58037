#include "render/native_trace_impl.h"

namespace transray::render::detail {
template void render_native_typed<double>(const scene::Scene&, const RenderSettings&, Film&, RenderReport&);
}  // namespace transray::render::detail
