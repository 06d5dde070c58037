# The golden runs: a few small frames whose every model figure is kept (tb/golden/*.json)
# and must repeat exactly (golden.sh; scripts/golden --update writes them anew).
if(TARGET transray)
  add_test(NAME golden_stats
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/golden.sh $<TARGET_FILE:transray> ${PROJECT_SOURCE_DIR})
  set_tests_properties(golden_stats PROPERTIES TIMEOUT 300)
endif()
