# Control bus of the load-balancing unit: master initiator, shared bus, worker targets.
add_library(transray_hw_ctrlbus STATIC worker_target.cpp control_bus.cpp bus_master.cpp)
target_include_directories(transray_hw_ctrlbus PUBLIC ${PROJECT_SOURCE_DIR}/hw)
target_link_libraries(transray_hw_ctrlbus PUBLIC transray_hw_switch transray_hw_trace SystemC::systemc)
