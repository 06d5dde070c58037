# The machine's firmware (worker, router, master, display, farm), written against
# sw/runtime only: no SystemC here, so it runs natively and on the T800 model alike.
add_library(transray_firmware STATIC setup.cpp frame_pool.cpp switch.cpp programs.cpp display.cpp lbu_master.cpp ray_switch.cpp deploy.cpp)
target_include_directories(transray_firmware PUBLIC ${PROJECT_SOURCE_DIR}/sw)
target_link_libraries(transray_firmware PUBLIC transray_render transray_runtime transray_accel transray_scene)
