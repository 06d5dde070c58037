# SPD benchmark statistics against the published table; one ctest entry per scene.
add_executable(spd_published_test spd_published_test.cpp)
target_link_libraries(spd_published_test PRIVATE Boost::unit_test_framework
                      nlohmann_json::nlohmann_json)
target_compile_definitions(spd_published_test PRIVATE BOOST_TEST_DYN_LINK)
target_include_directories(spd_published_test PRIVATE ${PROJECT_SOURCE_DIR}/tb)
add_dependencies(spd_published_test transray)
foreach(scene balls gears mount rings teapot tetra tree)
  add_test(NAME spd_published.${scene} COMMAND spd_published_test --run_test=${scene})
  set_tests_properties(spd_published.${scene} PROPERTIES TIMEOUT 600
    ENVIRONMENT "TRANSRAY_SOURCE_DIR=${PROJECT_SOURCE_DIR};TRANSRAY_EXE=$<TARGET_FILE:transray>")
endforeach()
