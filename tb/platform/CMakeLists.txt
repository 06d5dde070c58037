transray_unit_test(NAME platform_config SOURCES config_test.cpp LIBS transray_hw_platform)
target_include_directories(platform_config PRIVATE ${PROJECT_SOURCE_DIR}/tb)
