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

# The Python package (python/) and the shipped scenarios and assets it defaults to:
#   lib/python3/dist-packages/skyprune/     __init__.py, env.py, _paths.py, _skyprune*.so
#   share/skyprune/scenarios/, assets/      (the scenarios name ../assets/..., so the two go together)
# lib/python3/dist-packages is on Debian's python3 path for the prefix /usr; for another prefix set
# PYTHONPATH=<prefix>/lib/python3/dist-packages, or choose the folder with SKYPRUNE_PYTHON_INSTALL_DIR.
set(SKYPRUNE_PYTHON_INSTALL_DIR lib/python3/dist-packages CACHE STRING
    "Where `cmake --install` puts the Python package skyprune, relative to the prefix")
set(SKYPRUNE_DATA_INSTALL_DIR ${CMAKE_INSTALL_DATADIR}/skyprune)
install(DIRECTORY ${SKYPRUNE_SOURCE_ROOT}/scenarios ${SKYPRUNE_SOURCE_ROOT}/assets DESTINATION ${SKYPRUNE_DATA_INSTALL_DIR})
if(TARGET skyprune_python_module)
  # The installed package finds share/skyprune relative to itself, so the prefix can move.
  file(RELATIVE_PATH skyprune_python_to_data /prefix/${SKYPRUNE_PYTHON_INSTALL_DIR}/skyprune
       /prefix/${SKYPRUNE_DATA_INSTALL_DIR})
  set(SKYPRUNE_PYTHON_DATA_CODE
      "DATA_DIR = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), \"${skyprune_python_to_data}\"))")
  configure_file(${SKYPRUNE_SOURCE_ROOT}/python/skyprune/_paths.py.in ${CMAKE_BINARY_DIR}/python/install/_paths.py @ONLY)
  install(TARGETS skyprune_python_module LIBRARY DESTINATION ${SKYPRUNE_PYTHON_INSTALL_DIR}/skyprune)
  install(FILES ${SKYPRUNE_SOURCE_ROOT}/python/skyprune/__init__.py ${SKYPRUNE_SOURCE_ROOT}/python/skyprune/env.py
                ${CMAKE_BINARY_DIR}/python/install/_paths.py
          DESTINATION ${SKYPRUNE_PYTHON_INSTALL_DIR}/skyprune)
endif()
