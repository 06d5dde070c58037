# Scene model tests: NFF reader on every SPD file and on malformed input, the writer,
# effect analysis, the scenes the project ships (scenes/*.nff, gen-scene) and random scenes.
foreach(t nff_reader nff_errors nff_writer effects shipped_scenes random_scene)
  transray_unit_test(NAME scene_${t}_test SOURCES ${t}_test.cpp LIBS transray_scene)
  target_include_directories(scene_${t}_test PRIVATE ${PROJECT_SOURCE_DIR}/tb)
endforeach()
# gen-scene on the command line (random scenes, refusals).
if(TARGET transray)
  add_test(NAME scene_gen_scene_cli
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/gen_scene_cli_test.sh $<TARGET_FILE:transray>)
endif()
