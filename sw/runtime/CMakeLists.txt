# The T800 programming model (runtime.h, no SystemC) and its native implementation.
add_library(transray_runtime INTERFACE)
target_include_directories(transray_runtime INTERFACE ${PROJECT_SOURCE_DIR}/sw)
