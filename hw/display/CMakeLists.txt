# Display switch (a crossbar + routed links) and the frame buffer (PNG via libpng).
add_library(transray_hw_display STATIC frame_buffer.cpp display_switch.cpp)
target_include_directories(transray_hw_display PUBLIC ${PROJECT_SOURCE_DIR}/hw)
target_link_libraries(transray_hw_display PUBLIC transray_hw_switch SystemC::systemc PNG::PNG)
