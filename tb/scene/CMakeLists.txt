# Scene model tests: NFF reader on every SPD file and on malformed input, the writer,
# effect analysis, and the scenes the project ships (scenes/*.nff, gen-scene).
foreach(t nff_reader nff_errors nff_writer effects shipped_scenes)
  transray_unit_test(NAME scene_${t}_test SOURCES ${t}_test.cpp LIBS transray_scene)
  target_include_directories(scene_${t}_test PRIVATE ${PROJECT_SOURCE_DIR}/tb)
endforeach()
