# One executable, `transray`; every app/*_command.cpp is a subcommand.
file(GLOB command_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_command.cpp)
# The sweep's planner, process runner and report writers (app/sweep/).
file(GLOB sweep_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/sweep/*.cpp)
# The compare command's key-by-key difference (app/compare/); what the commands know of
# the stats keys (stats_keys.cpp).
file(GLOB compare_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/compare/*.cpp)
add_executable(transray main.cpp stats_keys.cpp ${command_sources} ${sweep_sources} ${compare_sources})
target_include_directories(transray PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(transray PRIVATE SystemC::systemc CLI11::CLI11 nlohmann_json::nlohmann_json)
# Link every library layer that exists (each sw/ and hw/ folder defines one).
foreach(lib transray_scene transray_rt transray_accel transray_runtime transray_render
            transray_firmware transray_hw_trace transray_hw_link transray_hw_t800
            transray_hw_switch transray_hw_ctrlbus transray_hw_display transray_hw_platform)
  if(TARGET ${lib})
    target_link_libraries(transray PRIVATE ${lib})
  endif()
endforeach()
set_target_properties(transray PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
