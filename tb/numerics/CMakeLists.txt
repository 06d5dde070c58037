# Image-level numerics tests (issue 5 item 5), each in float and in double, at small
# resolutions: scale/translation invariance and no speckle, floor acne, closed-mesh
# leaks through the grid, hand-over on region faces, no NaN/Inf anywhere.
foreach(t scale acne leak handover far_light)
  transray_unit_test(NAME numerics_${t}_test SOURCES ${t}_test.cpp LIBS transray_render TIMEOUT 120)
  target_include_directories(numerics_${t}_test PRIVATE ${PROJECT_SOURCE_DIR}/tb)
endforeach()

# The image-accuracy measurements of scripts/study (not a test): renders and prices
# the frames with hw/t800's cycle table, writes CSV.  sc_main entry: the T800 library
# links SystemC, whose main() calls sc_main.
if(TARGET transray_hw_t800)
  add_executable(numerics_study study_main.cpp)
  target_link_libraries(numerics_study PRIVATE transray_render transray_hw_t800)
  target_include_directories(numerics_study PRIVATE ${PROJECT_SOURCE_DIR}/tb)
  set_target_properties(numerics_study PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
endif()
