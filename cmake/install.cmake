# The controller API target, `cmake --install` and the CMake package (skyprune-config.cmake).
# Include at the end of the top-level CMakeLists, after every target it installs exists.
#
# Installed layout, under the prefix:
#   bin/skyprune                            the simulator
#   lib/skyprune/libskyprune_video.so       its video module (found next to bin/ at run time)
#   lib/libskyprune_<module>.a              the static libraries
#   include/skyprune/<module>/*.h           the headers: #include "sim/simulation.h"
#   include/skyprune/skyprune_version.h     the generated version header
#   lib/cmake/skyprune/                     the package (skyprune-config.cmake and its version file)
#   share/skyprune/{scenarios,assets}/      the shipped scenarios and the files they name
#   share/skyprune/scripts/                 the plot scripts the binary runs (plot_envelope.py)
#   <Python's site folder>/skyprune/        the Python package (SKYPRUNE_PYTHON_INSTALL_DIR)
#
# The package's targets (cmake/skyprune-config.cmake.in):
#   skyprune::controller_api   what a controller plugin builds against (control/plugin_abi.h);
#                              nothing to link, no dependency found
#   skyprune::sim              the simulation library (sim::Simulation, scenario loading) and the
#                              modules it links (control, physics, cutting, assets), with Bullet,
#                              Eigen, yaml-cpp, nlohmann_json and assimp found as dependencies
#   skyprune::skyprune         the installed simulator executable
# The renderer's static library is installed as a file; it is not part of an exported target.

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(SKYPRUNE_SOURCE_ROOT ${CMAKE_CURRENT_LIST_DIR}/..)
set(SKYPRUNE_INCLUDE_INSTALL_DIR ${CMAKE_INSTALL_INCLUDEDIR}/skyprune)
set(SKYPRUNE_PACKAGE_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/skyprune)

# The interface a controller plugin builds against: control/plugin_abi.h and the generated
# skyprune_version.h, plain C++17 (no Eigen: nothing of Eigen crosses the plugin boundary).
add_library(skyprune_controller_api INTERFACE)
add_library(skyprune::controller_api ALIAS skyprune_controller_api)
set_target_properties(skyprune_controller_api PROPERTIES EXPORT_NAME controller_api)
target_include_directories(skyprune_controller_api INTERFACE
  $<BUILD_INTERFACE:${SKYPRUNE_SOURCE_ROOT}/src>
  $<BUILD_INTERFACE:${CMAKE_BINARY_DIR}/generated/include>
  $<INSTALL_INTERFACE:${SKYPRUNE_INCLUDE_INSTALL_DIR}>)
target_compile_features(skyprune_controller_api INTERFACE cxx_std_17)

install(TARGETS skyprune EXPORT skyprune-targets RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS skyprune_controller_api EXPORT skyprune-targets)
install(TARGETS skyprune_video LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/skyprune)

# skyprune::sim and what it links, exported as skyprune::<module>. bullet_f64 (Bullet's double-
# precision libraries) is exported without paths: the package's config sets them from the Bullet
# it finds on the user's machine.
set(skyprune_exported_modules common version assets control physics cutting sim)
foreach(module IN LISTS skyprune_exported_modules)
  set_target_properties(skyprune_${module} PROPERTIES EXPORT_NAME ${module})
  install(TARGETS skyprune_${module} EXPORT skyprune-targets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
endforeach()
install(TARGETS bullet_f64 EXPORT skyprune-targets)
add_library(skyprune::sim ALIAS skyprune_sim)
# The renderer: a static library for those who link it by hand (not an exported target).
install(TARGETS skyprune_render ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})

# All headers of the library modules, in their module folders (the app's are not an interface).
install(DIRECTORY ${SKYPRUNE_SOURCE_ROOT}/src/ DESTINATION ${SKYPRUNE_INCLUDE_INSTALL_DIR}
        FILES_MATCHING PATTERN "*.h" PATTERN "app" EXCLUDE)
install(FILES ${CMAKE_BINARY_DIR}/generated/include/skyprune_version.h DESTINATION ${SKYPRUNE_INCLUDE_INSTALL_DIR})

install(EXPORT skyprune-targets NAMESPACE skyprune:: DESTINATION ${SKYPRUNE_PACKAGE_INSTALL_DIR})
configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/skyprune-config.cmake.in
  ${CMAKE_BINARY_DIR}/skyprune-config.cmake INSTALL_DESTINATION ${SKYPRUNE_PACKAGE_INSTALL_DIR})
# The plugin ABI has its own version (SKYPRUNE_CONTROLLER_ABI_VERSION, checked with the struct layout
# at load time); the package's follows the project and promises nothing across minor versions before
# 1.0: find_package(skyprune 0.2) accepts 0.2.x only.
write_basic_package_version_file(${CMAKE_BINARY_DIR}/skyprune-config-version.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/skyprune-config.cmake ${CMAKE_BINARY_DIR}/skyprune-config-version.cmake
        DESTINATION ${SKYPRUNE_PACKAGE_INSTALL_DIR})

# The Python package (python/) and the shipped scenarios and assets it defaults to:
#   <SKYPRUNE_PYTHON_INSTALL_DIR>/skyprune/  __init__.py, env.py, _paths.py, _skyprune*.so
#   share/skyprune/scenarios/, assets/      (the scenarios name ../assets/..., so the two go together)
# SKYPRUNE_PYTHON_INSTALL_DIR: python/CMakeLists.txt (from the module's interpreter).
set(SKYPRUNE_DATA_INSTALL_DIR ${CMAKE_INSTALL_DATADIR}/skyprune)
install(DIRECTORY ${SKYPRUNE_SOURCE_ROOT}/scenarios ${SKYPRUNE_SOURCE_ROOT}/assets DESTINATION ${SKYPRUNE_DATA_INSTALL_DIR})
# The plot scripts: the binary runs plot_envelope.py after a sweep (found as
# ../share/skyprune/scripts from bin/); the others draw a run folder's figures by hand.
install(PROGRAMS ${SKYPRUNE_SOURCE_ROOT}/scripts/plot_envelope.py ${SKYPRUNE_SOURCE_ROOT}/scripts/plot_runs.py
                 ${SKYPRUNE_SOURCE_ROOT}/scripts/plot_entry.py ${SKYPRUNE_SOURCE_ROOT}/scripts/plot_job.py
                 ${SKYPRUNE_SOURCE_ROOT}/scripts/plot_common.py
        DESTINATION ${SKYPRUNE_DATA_INSTALL_DIR}/scripts)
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
