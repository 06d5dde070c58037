# Programmable link crossbar (C004-like), its configuration arbitration and the routed
# data path (fabric) built from hw/link links.
add_library(transray_hw_switch STATIC arbiter.cpp commands.cpp crossbar.cpp fabric.cpp)
target_include_directories(transray_hw_switch PUBLIC ${PROJECT_SOURCE_DIR}/hw)
target_link_libraries(transray_hw_switch PUBLIC transray_hw_link transray_hw_trace SystemC::systemc)
