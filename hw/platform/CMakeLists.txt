# The platform: machine configuration (JSON + overrides + validation) and, on top of the
# hardware models, the builder that instantiates a machine and runs the firmware on it.
add_library(transray_hw_platform config.cpp)
target_include_directories(transray_hw_platform PUBLIC ${PROJECT_SOURCE_DIR}/hw ${PROJECT_SOURCE_DIR}/sw)
target_link_libraries(transray_hw_platform PUBLIC nlohmann_json::nlohmann_json)
