# rt kernels: every test case runs in float and in double.
foreach(t sphere triangle cone bounds spawn triangulate kernel_costs)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${t}_test.cpp)
    transray_unit_test(NAME rt_${t}_test SOURCES ${t}_test.cpp LIBS transray_rt)
    target_include_directories(rt_${t}_test PRIVATE ${PROJECT_SOURCE_DIR}/tb)
  endif()
endforeach()
# Watertightness on the SPD meshes (reads ../shared/scenes/spd through the NFF reader).
if(TARGET transray_scene)
  transray_unit_test(NAME rt_spd_mesh_test SOURCES spd_mesh_test.cpp LIBS transray_rt transray_scene)
  target_include_directories(rt_spd_mesh_test PRIVATE ${PROJECT_SOURCE_DIR}/tb)
endif()
