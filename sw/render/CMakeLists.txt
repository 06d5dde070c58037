# Ray kernel, shading, film, outputs and the native (host) reference renderer.
# The build's provenance (build_info.h), regenerated at every build, rewritten only when
# the commit changes.
add_custom_target(transray_build_info
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/build_info.cpp
          -DVERSION=${PROJECT_VERSION} -P ${PROJECT_SOURCE_DIR}/cmake/build_info.cmake
  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/build_info.cpp
  COMMENT "" VERBATIM)
add_library(transray_render STATIC
  settings.cpp film.cpp output.cpp database.cpp eye_coverage.cpp kernel_ops.cpp native_renderer.cpp
  native_trace_float.cpp native_trace_double.cpp ${CMAKE_CURRENT_BINARY_DIR}/build_info.cpp)
add_dependencies(transray_render transray_build_info)
target_include_directories(transray_render PUBLIC ${PROJECT_SOURCE_DIR}/sw)
target_link_libraries(transray_render
  PUBLIC transray_scene transray_rt transray_accel glm::glm nlohmann_json::nlohmann_json
  PRIVATE PNG::PNG CLI11::CLI11 Threads::Threads)
