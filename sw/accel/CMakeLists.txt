# Spatial subdivision: uniform grid, 3-D DDA, mailbox, regions and their allocation.
add_library(transray_accel STATIC grid.cpp paged_vector.cpp region_map.cpp)
target_include_directories(transray_accel PUBLIC ${PROJECT_SOURCE_DIR}/sw)
target_link_libraries(transray_accel PUBLIC transray_rt glm::glm)
