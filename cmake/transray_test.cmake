# Test helpers shared by every tb/ folder.
#
# transray_unit_test(NAME <name> SOURCES <files> LIBS <targets>)
#   A Boost.Test executable with Boost's own main (no SystemC); one CTest entry.
#
# transray_sc_bench(NAME <name> SOURCES <files> LIBS <targets> CASES <case>...)
#   A SystemC testbench: sc_main hands over to Boost.Test (tb/common/sc_boost_main.cpp).
#   SystemC elaborates once per process, so every case is its own CTest entry
#   (run with --run_test=<case>) and gets a fresh kernel.

function(transray_unit_test)
  cmake_parse_arguments(T "" "NAME;TIMEOUT" "SOURCES;LIBS" ${ARGN})
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE ${T_LIBS} Boost::unit_test_framework)
  target_compile_definitions(${T_NAME} PRIVATE BOOST_TEST_DYN_LINK)
  add_test(NAME ${T_NAME} COMMAND ${T_NAME})
  set_tests_properties(${T_NAME} PROPERTIES TIMEOUT ${T_TIMEOUT}
    ENVIRONMENT "TRANSRAY_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endfunction()

function(transray_sc_bench)
  cmake_parse_arguments(T "" "NAME;TIMEOUT" "SOURCES;LIBS;CASES" ${ARGN})
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE ${T_LIBS} tb_sc_main)
  # libsystemc.so calls sc_main, which lives in the static tb_sc_main: pull it in even
  # though the linker meets the archive before the shared library that needs it.
  target_link_options(${T_NAME} PRIVATE -Wl,--undefined=sc_main)
  foreach(c ${T_CASES})
    add_test(NAME ${T_NAME}.${c} COMMAND ${T_NAME} --run_test=${c})
    set_tests_properties(${T_NAME}.${c} PROPERTIES TIMEOUT ${T_TIMEOUT}
      ENVIRONMENT "TRANSRAY_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
  endforeach()
endfunction()
