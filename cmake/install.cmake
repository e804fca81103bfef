# The controller API target, `cmake --install` and the CMake package (skyprune-config.cmake).
# Include at the end of the top-level CMakeLists, after every target it installs exists.
#
# Installed layout, under the prefix:
#   bin/skyprune                            the simulator
#   lib/skyprune/libskyprune_video.so       its video module (found next to bin/ at run time)
#   lib/libskyprune_<module>.a              the static libraries
#   include/skyprune/<module>/*.h           the headers: #include "control/attitude_controller.h"
#   lib/cmake/skyprune/                     the package: skyprune::controller_api, skyprune::skyprune
#
# The package is light on purpose: a plugin needs the attitude-controller header and Eigen only
# (skyprune::controller_api), not Bullet, yaml-cpp or the renderer's libraries. The static
# libraries are installed as files for those who link them by hand.

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(SKYPRUNE_SOURCE_ROOT ${CMAKE_CURRENT_LIST_DIR}/..)
set(SKYPRUNE_INCLUDE_INSTALL_DIR ${CMAKE_INSTALL_INCLUDEDIR}/skyprune)
set(SKYPRUNE_PACKAGE_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/skyprune)

# The interface a controller plugin builds against (control/attitude_controller.h + Eigen).
add_library(skyprune_controller_api INTERFACE)
add_library(skyprune::controller_api ALIAS skyprune_controller_api)
set_target_properties(skyprune_controller_api PROPERTIES EXPORT_NAME controller_api)
target_include_directories(skyprune_controller_api INTERFACE
  $<BUILD_INTERFACE:${SKYPRUNE_SOURCE_ROOT}/src>
  $<INSTALL_INTERFACE:${SKYPRUNE_INCLUDE_INSTALL_DIR}>)
target_link_libraries(skyprune_controller_api INTERFACE Eigen3::Eigen)
target_compile_features(skyprune_controller_api INTERFACE cxx_std_17)

install(TARGETS skyprune EXPORT skyprune-targets RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS skyprune_controller_api EXPORT skyprune-targets)
install(TARGETS skyprune_video LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/skyprune)

# Every module library that this tree defines (the list grows as modules are added).
foreach(module IN ITEMS common assets control physics cutting render sim)
  if(TARGET skyprune_${module})
    get_target_property(type skyprune_${module} TYPE)
  endif()
  if(TARGET skyprune_${module} AND type STREQUAL "STATIC_LIBRARY")
    install(TARGETS skyprune_${module} ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
  endif()
endforeach()

# All headers of the library modules, in their module folders (the app's are not an interface).
install(DIRECTORY ${SKYPRUNE_SOURCE_ROOT}/src/ DESTINATION ${SKYPRUNE_INCLUDE_INSTALL_DIR}
        FILES_MATCHING PATTERN "*.h" PATTERN "app" EXCLUDE)

install(EXPORT skyprune-targets NAMESPACE skyprune:: DESTINATION ${SKYPRUNE_PACKAGE_INSTALL_DIR})
configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/skyprune-config.cmake.in
  ${CMAKE_BINARY_DIR}/skyprune-config.cmake INSTALL_DESTINATION ${SKYPRUNE_PACKAGE_INSTALL_DIR})
# The plugin ABI has its own version (SKYPRUNE_CONTROLLER_ABI_VERSION, checked at load time); the
# package's follows the project and promises nothing across minor versions before 1.0.
write_basic_package_version_file(${CMAKE_BINARY_DIR}/skyprune-config-version.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/skyprune-config.cmake ${CMAKE_BINARY_DIR}/skyprune-config-version.cmake
        DESTINATION ${SKYPRUNE_PACKAGE_INSTALL_DIR})
