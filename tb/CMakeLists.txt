# Shared test support, then every tb/<area>/ that has a CMakeLists.txt.
add_library(tb_sc_main STATIC common/sc_boost_main.cpp)
target_link_libraries(tb_sc_main PUBLIC SystemC::systemc Boost::unit_test_framework)
target_compile_definitions(tb_sc_main PUBLIC BOOST_TEST_DYN_LINK BOOST_TEST_NO_MAIN
                                             BOOST_TEST_ALTERNATIVE_INIT_API)
target_include_directories(tb_sc_main PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

# CONFIGURE_DEPENDS: a build tree made before a new tb/<area>/ existed picks it up.
file(GLOB areas LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(area ${areas})
  if(IS_DIRECTORY ${area} AND EXISTS ${area}/CMakeLists.txt)
    add_subdirectory(${area})
  endif()
endforeach()
