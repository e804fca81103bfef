# Off-screen renderer: headless EGL + OpenGL 3.3 core, OpenCV for annotation, FFmpeg's libraries
# (libavformat, libavcodec with libx264, libswscale) for the H.264 MP4.
# Include from the top-level CMakeLists after the other modules (it links skyprune_assets for the
# mesh loader, nothing of Bullet, and uses SKYPRUNE_WARNINGS).
#
# GL entry points are called directly (GL_GLEXT_PROTOTYPES) and resolved against glvnd's libOpenGL,
# which exports all core functions; no extension loader is needed.
#
# Debian packages: libegl-dev libopengl-dev libgl-dev libegl-mesa0 libgl1-mesa-dri
#   libopencv-core-dev libopencv-imgproc-dev libopencv-imgcodecs-dev (the tests) libpng-dev ffmpeg
#   libavformat-dev libavcodec-dev libswscale-dev libavutil-dev
#   (not libopencv-dev: it pulls in highgui and Qt).

set(SKYPRUNE_RENDER_ROOT ${CMAKE_CURRENT_LIST_DIR}/..)

# OpenCV: Debian ships OpenCVConfig.cmake only in libopencv-dev, which also pulls highgui and Qt. Use
# the config when it is there; otherwise find the four modules' headers and libraries directly.
set(skyprune_opencv_modules core imgproc imgcodecs)
find_package(OpenCV QUIET COMPONENTS ${skyprune_opencv_modules})
if(OpenCV_FOUND)
  set(SKYPRUNE_OPENCV_LIBS opencv_core opencv_imgproc)
  set(SKYPRUNE_OPENCV_IMGCODECS opencv_imgcodecs)
else()
  find_path(SKYPRUNE_OPENCV_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4)
  if(NOT SKYPRUNE_OPENCV_INCLUDE_DIR)
    message(FATAL_ERROR "OpenCV headers not found: install libopencv-core-dev libopencv-imgproc-dev "
                        "libopencv-imgcodecs-dev")
  endif()
  set(SKYPRUNE_OPENCV_LIBS)
  foreach(m IN LISTS skyprune_opencv_modules)
    find_library(SKYPRUNE_OPENCV_${m}_LIBRARY opencv_${m})
    if(NOT SKYPRUNE_OPENCV_${m}_LIBRARY)
      message(FATAL_ERROR "libopencv_${m} not found: install libopencv-${m}-dev")
    endif()
    if(NOT TARGET skyprune::opencv_${m})
      add_library(skyprune::opencv_${m} UNKNOWN IMPORTED)
      set_target_properties(skyprune::opencv_${m} PROPERTIES
        IMPORTED_LOCATION ${SKYPRUNE_OPENCV_${m}_LIBRARY}
        INTERFACE_INCLUDE_DIRECTORIES ${SKYPRUNE_OPENCV_INCLUDE_DIR})
    endif()
    if(m STREQUAL "imgcodecs")
      set(SKYPRUNE_OPENCV_IMGCODECS skyprune::opencv_${m})
    else()
      list(APPEND SKYPRUNE_OPENCV_LIBS skyprune::opencv_${m})
    endif()
  endforeach()
  set(OpenCV_INCLUDE_DIRS ${SKYPRUNE_OPENCV_INCLUDE_DIR})
endif()
find_package(PkgConfig REQUIRED)
pkg_check_modules(SKYPRUNE_LIBAV REQUIRED IMPORTED_TARGET libavformat libavcodec libswscale libavutil)
set(OpenGL_GL_PREFERENCE GLVND)
find_package(OpenGL REQUIRED COMPONENTS OpenGL EGL)
# The video's PNG frames are written with libpng (render/png_writer.h), not OpenCV's imgcodecs:
# loading imgcodecs brings GDAL, Poppler, GDCM and more, about 40 MB of resident memory. Only the
# tests read images back with imgcodecs (SKYPRUNE_OPENCV_IMGCODECS).
find_package(PNG REQUIRED)

file(GLOB skyprune_render_srcs CONFIGURE_DEPENDS ${SKYPRUNE_RENDER_ROOT}/src/render/*.cpp)
list(REMOVE_ITEM skyprune_render_srcs ${SKYPRUNE_RENDER_ROOT}/src/render/video_sink.cpp)
add_library(skyprune_render STATIC ${skyprune_render_srcs})
target_include_directories(skyprune_render PUBLIC ${SKYPRUNE_RENDER_ROOT}/src)
# Third-party headers as system headers so -Werror applies to our code only.
target_include_directories(skyprune_render SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_compile_options(skyprune_render PRIVATE ${SKYPRUNE_WARNINGS})
target_link_libraries(skyprune_render
  PUBLIC skyprune_assets Eigen3::Eigen ${SKYPRUNE_OPENCV_LIBS}
  PRIVATE OpenGL::OpenGL OpenGL::EGL PkgConfig::SKYPRUNE_LIBAV PNG::PNG)

# The video module the simulator loads when a run asks for a video (render/frame_sink.h): loading
# OpenCV's video I/O and FFmpeg only then keeps every other process's start-up short.
add_library(skyprune_video MODULE ${SKYPRUNE_RENDER_ROOT}/src/render/video_sink.cpp)
target_compile_options(skyprune_video PRIVATE ${SKYPRUNE_WARNINGS})
target_link_libraries(skyprune_video PRIVATE skyprune_render)
set_target_properties(skyprune_video PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
