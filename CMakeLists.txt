cmake_minimum_required(VERSION 3.25)
project(skyprune VERSION 0.2.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
# Invariant checks (assert) stay on in release builds: see docs in README, "Errors".
string(REPLACE "-DNDEBUG" "" CMAKE_CXX_FLAGS_RELEASE "${CMAKE_CXX_FLAGS_RELEASE}")

# The video module is a shared object: everything it links must be position independent.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

option(SKYPRUNE_WERROR "Treat warnings as errors" ON)
set(SKYPRUNE_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
if(SKYPRUNE_WERROR)
  list(APPEND SKYPRUNE_WARNINGS -Werror)
endif()

# Bullet in double precision: Debian ships it as the "-float64" configuration.
find_package(Bullet REQUIRED CONFIG CONFIGS BulletConfig-float64.cmake)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(assimp REQUIRED)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)

add_library(bullet_f64 INTERFACE)
target_compile_definitions(bullet_f64 INTERFACE BT_USE_DOUBLE_PRECISION)
# Bullet's headers are not warning-clean: include them as system headers.
# (The installed package sets the paths anew from the Bullet it finds: cmake/skyprune-config.cmake.in.)
target_include_directories(bullet_f64 SYSTEM INTERFACE $<BUILD_INTERFACE:${BULLET_ROOT_DIR}/${BULLET_INCLUDE_DIR}>)
target_link_directories(bullet_f64 INTERFACE $<BUILD_INTERFACE:${BULLET_ROOT_DIR}/${BULLET_LIBRARY_DIRS}>)
target_link_libraries(bullet_f64 INTERFACE BulletDynamics-float64 BulletCollision-float64 LinearMath-float64)

function(skyprune_module name)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/${name}/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/src/${name}/*/*.cpp)
  add_library(skyprune_${name} STATIC ${srcs})
  target_include_directories(skyprune_${name} PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/src>
                             $<INSTALL_INTERFACE:include/skyprune>)
  target_compile_options(skyprune_${name} PRIVATE ${SKYPRUNE_WARNINGS})
endfunction()

# version: the version and the git commit of the build (common/version.h; cmake/version.cmake).
include(cmake/version.cmake)

# common: header-only helpers any module may use (standard library alone).
add_library(skyprune_common INTERFACE)
target_include_directories(skyprune_common INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/src>
                           $<INSTALL_INTERFACE:include/skyprune>)

# assets: mesh files through assimp, generated meshes and their plane split (Eigen; no Bullet).
skyprune_module(assets)
target_link_libraries(skyprune_assets PUBLIC Eigen3::Eigen PRIVATE assimp::assimp)

# control: Eigen only (no Bullet, no YAML, no clock).
skyprune_module(control)
target_link_libraries(skyprune_control PUBLIC Eigen3::Eigen PRIVATE skyprune_common)

# physics: Bullet, Eigen; meshes from assets.
skyprune_module(physics)
target_link_libraries(skyprune_physics PUBLIC skyprune_assets Eigen3::Eigen bullet_f64)

# cutting: the pure cutting model (Eigen) and its Bullet glue (cut_engine.*).
skyprune_module(cutting)
target_link_libraries(skyprune_cutting PUBLIC Eigen3::Eigen skyprune_physics bullet_f64 PRIVATE skyprune_common)

# render: headless EGL + OpenGL, OpenCV annotation and video (cmake/render.cmake).
include(cmake/render.cmake)

# sim: scenario loading, the loop, recorder.
skyprune_module(sim)
target_link_libraries(skyprune_sim PUBLIC skyprune_control skyprune_physics skyprune_cutting skyprune_version yaml-cpp
                      nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS})
target_include_directories(skyprune_sim SYSTEM PUBLIC $<BUILD_INTERFACE:${EIGEN3_INCLUDE_DIRS}>)
target_compile_definitions(skyprune_sim PRIVATE SKYPRUNE_VIDEO_MODULE_DIR="${CMAKE_BINARY_DIR}")

# replay: skyprune view's page and glTF file (cmake/replay.cmake).
include(cmake/replay.cmake)

file(GLOB app_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/app/*.cpp)
add_executable(skyprune ${app_srcs})
add_dependencies(skyprune skyprune_video)
target_compile_options(skyprune PRIVATE ${SKYPRUNE_WARNINGS})
target_link_libraries(skyprune PRIVATE skyprune_sim skyprune_replay CLI11::CLI11)

# The Python module skyprune (pybind11): python/, importable from <build>/python.
add_subdirectory(python)

enable_testing()
add_subdirectory(tests)
add_subdirectory(bench)

# Install rules and the CMake package (find_package(skyprune)): cmake/install.cmake.
include(cmake/install.cmake)
