# OS-link and DS-link models at three fidelities behind hw/link/link_if.h.
add_library(transray_hw_link STATIC link_params.cpp)
target_include_directories(transray_hw_link PUBLIC ${PROJECT_SOURCE_DIR}/hw ${PROJECT_SOURCE_DIR})
target_link_libraries(transray_hw_link PUBLIC SystemC::systemc transray_hw_trace)
