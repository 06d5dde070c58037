# OS-link and DS-link models at three fidelities behind hw/link/link_if.h.
add_library(transray_hw_link STATIC
  link_params.cpp os_engine.cpp ds_engine.cpp engine_link.cpp
  os_bit_link.cpp ds_bit_link.cpp make_link.cpp)
target_include_directories(transray_hw_link PUBLIC ${PROJECT_SOURCE_DIR}/hw ${PROJECT_SOURCE_DIR})
# sc_spawn (the bit-level processes) needs the dynamic-process API.
target_compile_definitions(transray_hw_link PRIVATE SC_INCLUDE_DYNAMIC_PROCESSES)
target_link_libraries(transray_hw_link PUBLIC SystemC::systemc transray_hw_trace transray_hw_sched)
# The OS engine at -O3: it is integer arithmetic only, so no image or timing can change
# with the optimisation level (the project's -O2 keeps floating point as the native
# renderer has it), and it is the message fidelity's hot loop: balls 32x32 on
# supernode64, 2.513 G -> 2.470 G instructions, I1 misses -4.5 % (docs/links.md 9).
set_source_files_properties(os_engine.cpp PROPERTIES COMPILE_OPTIONS "-O3")
