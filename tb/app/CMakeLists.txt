# The `transray sweep` command: its planner and report writers (unit), and the command end
# to end on a small machine.
transray_unit_test(NAME app_sweep
  SOURCES sweep_test.cpp ${PROJECT_SOURCE_DIR}/app/sweep/plan.cpp ${PROJECT_SOURCE_DIR}/app/sweep/report.cpp
          ${PROJECT_SOURCE_DIR}/app/sweep/resume.cpp ${PROJECT_SOURCE_DIR}/app/sweep/sensitivity.cpp
          ${PROJECT_SOURCE_DIR}/app/stats_keys.cpp
  LIBS nlohmann_json::nlohmann_json transray_render)
target_include_directories(app_sweep PRIVATE ${PROJECT_SOURCE_DIR}/app ${PROJECT_SOURCE_DIR}/hw ${PROJECT_SOURCE_DIR}/tb)
# `transray compare`: the key-by-key difference (unit) and the command end to end.
transray_unit_test(NAME app_compare
  SOURCES compare_test.cpp ${PROJECT_SOURCE_DIR}/app/compare/stats_diff.cpp ${PROJECT_SOURCE_DIR}/app/stats_keys.cpp
  LIBS nlohmann_json::nlohmann_json)
target_include_directories(app_compare PRIVATE ${PROJECT_SOURCE_DIR}/app)
if(TARGET transray)
  add_test(NAME app_compare_cli
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/compare_cli_test.sh $<TARGET_FILE:transray>
            ${PROJECT_SOURCE_DIR}/scenes/glass.nff ${PROJECT_SOURCE_DIR}/hw/configs/grid2x2.json)
endif()
if(TARGET transray)
  add_test(NAME app_sweep_cli
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sweep_cli_test.sh $<TARGET_FILE:transray>
            ${PROJECT_SOURCE_DIR}/scenes/glass.nff ${PROJECT_SOURCE_DIR}/hw/configs/grid2x2.json)
  set_tests_properties(app_sweep_cli PROPERTIES TIMEOUT 300)
  # scripts/sensitivity (the one-at-a-time study of the unconfirmed figures) on a small frame.
  add_test(NAME scripts_sensitivity
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sensitivity_cli_test.sh $<TARGET_FILE:transray> ${PROJECT_SOURCE_DIR})
  set_tests_properties(scripts_sensitivity PROPERTIES TIMEOUT 300)
endif()
# The SystemC floor benchmark runs and reports its three figures (values are host timings:
# printed, never asserted).
if(TARGET transray)
  add_test(NAME app_bench_systemc COMMAND transray bench-systemc --events 1000 --pending 16)
  set_tests_properties(app_bench_systemc PROPERTIES
    PASS_REGULAR_EXPRESSION "\"delta_thread_ns\".*\"thread_wakes\": 1000.*\"timed_thread_ns\"")
endif()
