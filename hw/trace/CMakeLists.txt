# Tracing service (--vcd / --trace): selected signals into one VCD file.
add_library(transray_hw_trace STATIC trace.cpp)
target_include_directories(transray_hw_trace PUBLIC ${PROJECT_SOURCE_DIR}/hw ${PROJECT_SOURCE_DIR})
target_link_libraries(transray_hw_trace PUBLIC SystemC::systemc)
