# The platform: machine configuration (JSON + overrides + validation; no SystemC) and,
# on top of the hardware models, the builder that instantiates a machine, loads the
# firmware and runs it, and the `render --arch` driver.
add_library(transray_hw_platform_config STATIC config.cpp)
target_include_directories(transray_hw_platform_config PUBLIC ${PROJECT_SOURCE_DIR}/hw ${PROJECT_SOURCE_DIR}/sw)
target_link_libraries(transray_hw_platform_config PUBLIC nlohmann_json::nlohmann_json)

add_library(transray_hw_platform STATIC machine.cpp efficiency_breakdown.cpp worker_load.cpp progress_line.cpp stall_suspects.cpp elaborate.cpp stats_json.cpp frame_store_port.cpp host_memory.cpp render_machine.cpp timeline.cpp network_map.cpp wire_sampler.cpp)
target_include_directories(transray_hw_platform PUBLIC ${PROJECT_SOURCE_DIR}/hw ${PROJECT_SOURCE_DIR}/sw)
target_compile_definitions(transray_hw_platform PRIVATE SC_INCLUDE_DYNAMIC_PROCESSES)
target_link_libraries(transray_hw_platform
  PUBLIC transray_hw_platform_config transray_firmware transray_hw_t800 transray_hw_link
         transray_hw_ctrlbus transray_hw_display transray_hw_switch transray_hw_trace transray_hw_sched
         SystemC::systemc nlohmann_json::nlohmann_json
  PRIVATE CLI11::CLI11)
