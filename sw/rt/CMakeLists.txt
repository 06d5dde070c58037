# Geometry kernels.  The hot kernels (intersect.h, bounds.h, spawn.h) are header-inline
# templates so the renderer's inner loop inlines them; only the triangulator is compiled.
add_library(transray_rt STATIC triangulate.cpp)
target_include_directories(transray_rt PUBLIC ${PROJECT_SOURCE_DIR}/sw)
target_link_libraries(transray_rt PUBLIC glm::glm)
