# Ray kernel, shading, film, outputs and the native (host) reference renderer.
add_library(transray_render STATIC
  settings.cpp film.cpp output.cpp database.cpp eye_coverage.cpp kernel_ops.cpp native_renderer.cpp
  native_trace_float.cpp native_trace_double.cpp)
target_include_directories(transray_render PUBLIC ${PROJECT_SOURCE_DIR}/sw)
target_link_libraries(transray_render
  PUBLIC transray_scene transray_rt transray_accel glm::glm nlohmann_json::nlohmann_json
  PRIVATE PNG::PNG CLI11::CLI11 Threads::Threads)
