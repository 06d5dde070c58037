# Renderer tests: camera conventions, shading terms, determinism and effects (library
# level), and the command line (runs the transray executable).
foreach(t camera shading determinism)
  transray_unit_test(NAME render_${t}_test SOURCES ${t}_test.cpp LIBS transray_render)
  target_include_directories(render_${t}_test PRIVATE ${PROJECT_SOURCE_DIR}/tb)
endforeach()
