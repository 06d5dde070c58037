# Scene model, NFF reader/writer and effect analysis.  No SystemC, no renderer.
add_library(transray_scene STATIC nff_reader.cpp nff_writer.cpp effects.cpp generators.cpp random_scene.cpp)
target_include_directories(transray_scene PUBLIC ${PROJECT_SOURCE_DIR}/sw)
target_link_libraries(transray_scene PUBLIC glm::glm)
