# Renderer tests: camera conventions, shading terms, determinism and effects (library
# level), and the command line (runs the transray executable).
foreach(t camera shading determinism eye_coverage skip_walk shadow_cache)
  transray_unit_test(NAME render_${t}_test SOURCES ${t}_test.cpp LIBS transray_render)
  target_include_directories(render_${t}_test PRIVATE ${PROJECT_SOURCE_DIR}/tb)
endforeach()

# The outputs' all-or-none commit, with renames made to fail.
transray_unit_test(NAME render_output_test SOURCES output_test.cpp LIBS transray_render)

transray_unit_test(NAME render_cli_test SOURCES cli_test.cpp LIBS transray_render nlohmann_json::nlohmann_json)
target_include_directories(render_cli_test PRIVATE ${PROJECT_SOURCE_DIR}/tb)
target_compile_definitions(render_cli_test PRIVATE TRANSRAY_BIN="$<TARGET_FILE:transray>")
add_dependencies(render_cli_test transray)
