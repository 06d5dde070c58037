# rt kernels: every test case runs in float and in double.
foreach(t sphere triangle cone bounds spawn triangulate kernel_costs)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${t}_test.cpp)
    transray_unit_test(NAME rt_${t}_test SOURCES ${t}_test.cpp LIBS transray_rt)
    target_include_directories(rt_${t}_test PRIVATE ${PROJECT_SOURCE_DIR}/tb)
  endif()
endforeach()
