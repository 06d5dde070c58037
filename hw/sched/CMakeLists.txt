# Schedule perturbation (debug.schedule_perturbation): a check that no model depends on
# the order SystemC runs the processes of one instant in.
add_library(transray_hw_sched STATIC schedule_perturbation.cpp)
target_include_directories(transray_hw_sched PUBLIC ${PROJECT_SOURCE_DIR}/hw ${PROJECT_SOURCE_DIR})
target_link_libraries(transray_hw_sched PUBLIC SystemC::systemc)
