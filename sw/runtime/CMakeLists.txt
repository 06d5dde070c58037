# The T800 programming model (runtime.h, no SystemC) and its native implementation
# (a cooperative scheduler on the host: one coroutine per process).
add_library(transray_runtime STATIC native_coroutine.cpp native_machine.cpp processor_memory.cpp)
target_include_directories(transray_runtime PUBLIC ${PROJECT_SOURCE_DIR}/sw)
