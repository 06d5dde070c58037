# The T800 transputer model (implements sw/runtime in SystemC/TLM-2.0).
add_library(transray_hw_t800 STATIC t800_params.cpp link_engine.cpp cpu.cpp t800.cpp utilisation.cpp)
target_include_directories(transray_hw_t800 PUBLIC ${PROJECT_SOURCE_DIR}/hw ${PROJECT_SOURCE_DIR})
target_link_libraries(transray_hw_t800 PUBLIC SystemC::systemc transray_runtime transray_hw_link)
