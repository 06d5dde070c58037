foreach(t dda grid region overlap paged_vector skip)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${t}_test.cpp)
    transray_unit_test(NAME accel_${t}_test SOURCES ${t}_test.cpp LIBS transray_accel)
  endif()
endforeach()

# The page-image tests again with memfd_create refused: the temporary-file fallback.
add_library(refuse_memfd SHARED refuse_memfd.cpp)
add_test(NAME accel_paged_vector_file_fallback COMMAND accel_paged_vector_test)
set_tests_properties(accel_paged_vector_file_fallback PROPERTIES
  ENVIRONMENT "LD_PRELOAD=$<TARGET_FILE:refuse_memfd>;TRANSRAY_EXPECT_IMAGE_BACKING=file")
add_dependencies(accel_paged_vector_test refuse_memfd)
