cmake_minimum_required(VERSION 3.22)
project(transray VERSION 0.1 LANGUAGES CXX)

# Debian's libsystemc 2.3.4 is built as C++17; every translation unit must match
# (sc_api_version link check), so the standard is pinned here, once, for all targets.
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
# -O2 without -ffast-math: the native and simulated images must agree bit for bit,
# so floating point follows IEEE semantics everywhere (no FMA contraction either).
set(CMAKE_CXX_FLAGS_RELEASE "-O2")
add_compile_options(-Wall -Wextra -ffp-contract=off)

find_package(PkgConfig REQUIRED)
pkg_check_modules(SYSTEMC REQUIRED IMPORTED_TARGET systemc>=2.3.4)
add_library(SystemC::systemc ALIAS PkgConfig::SYSTEMC)
find_package(glm REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(PNG REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(Boost 1.74 REQUIRED COMPONENTS unit_test_framework)
find_package(Threads REQUIRED)

enable_testing()
include(cmake/transray_test.cmake)

# Layers, lowest first: firmware and renderer (sw/) never see SystemC; the hardware
# models (hw/) implement sw/runtime; app/ is the single `transray` executable.
foreach(dir sw/scene sw/rt sw/accel sw/runtime sw/render sw/firmware
            hw/trace hw/sched hw/link hw/t800 hw/switch hw/ctrlbus hw/display hw/platform
            app tb)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
