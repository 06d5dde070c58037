# Image-level numerics tests (issue 5 item 5), each in float and in double, at small
# resolutions: scale/translation invariance and no speckle, floor acne, closed-mesh
# leaks through the grid, hand-over on region faces, no NaN/Inf anywhere.
foreach(t scale acne leak handover)
  transray_unit_test(NAME numerics_${t}_test SOURCES ${t}_test.cpp LIBS transray_render TIMEOUT 120)
  target_include_directories(numerics_${t}_test PRIVATE ${PROJECT_SOURCE_DIR}/tb)
endforeach()
