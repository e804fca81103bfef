# replay: skyprune view's web page and glTF file from a run folder (src/replay/). The page's
# template and script (viewer/) and three.js (npm, pinned in viewer/package-lock.json) are embedded
# into the library as a generated source, so that the installed binary needs no file beside it.
find_package(TinyGLTF REQUIRED)

set(SKYPRUNE_VIEWER_DIR ${CMAKE_CURRENT_SOURCE_DIR}/viewer)
set(SKYPRUNE_THREE_DIR ${SKYPRUNE_VIEWER_DIR}/node_modules/three)
if(NOT EXISTS ${SKYPRUNE_THREE_DIR}/build/three.module.min.js)
  # scripts/setup runs `npm ci` in viewer/; a build started without it fetches the locked packages here.
  find_program(SKYPRUNE_NPM npm)
  if(NOT SKYPRUNE_NPM)
    message(FATAL_ERROR "viewer/node_modules is missing and npm is not installed: run scripts/setup (it installs "
                        "Debian's npm and runs `npm ci` in viewer/)")
  endif()
  message(STATUS "viewer: npm ci (three.js for the replay page, viewer/package-lock.json)")
  execute_process(COMMAND ${SKYPRUNE_NPM} ci --no-audit --no-fund WORKING_DIRECTORY ${SKYPRUNE_VIEWER_DIR}
                  RESULT_VARIABLE npm_rc)
  if(NOT npm_rc EQUAL 0 OR NOT EXISTS ${SKYPRUNE_THREE_DIR}/build/three.module.min.js)
    message(FATAL_ERROR "viewer: `npm ci` failed (${npm_rc}): three.js is needed to build the replay page")
  endif()
endif()

set(replay_inputs
    "kPageTemplate|${SKYPRUNE_VIEWER_DIR}/replay.html"
    "kPageScript|${SKYPRUNE_VIEWER_DIR}/replay.js"
    "kThreeModule|${SKYPRUNE_THREE_DIR}/build/three.module.min.js"
    "kOrbitControls|${SKYPRUNE_THREE_DIR}/examples/jsm/controls/OrbitControls.js")
set(replay_files)
foreach(pair IN LISTS replay_inputs)
  string(FIND "${pair}" "|" bar)
  math(EXPR start "${bar} + 1")
  string(SUBSTRING "${pair}" ${start} -1 path)
  list(APPEND replay_files ${path})
endforeach()
set(replay_generated ${CMAKE_BINARY_DIR}/generated/replay_resources.cpp)
list(JOIN replay_inputs "@@" replay_inputs_arg)
add_custom_command(
  OUTPUT ${replay_generated}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_BINARY_DIR}/generated
  COMMAND ${CMAKE_COMMAND} -DOUT=${replay_generated} -DNAMESPACE=skyprune::replay::resources
          "-DINPUTS=${replay_inputs_arg}" -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_text.cmake
  DEPENDS ${replay_files} ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_text.cmake
  COMMENT "Embedding the replay page and three.js"
  VERBATIM)

skyprune_module(replay)
target_sources(skyprune_replay PRIVATE ${replay_generated})
# One string literal per file, far beyond the 64 KiB ISO C++ asks compilers to support (GCC has no limit).
set_source_files_properties(${replay_generated} PROPERTIES COMPILE_OPTIONS "-Wno-overlength-strings")
target_link_libraries(skyprune_replay PUBLIC skyprune_assets Eigen3::Eigen nlohmann_json::nlohmann_json
                      PRIVATE yaml-cpp TinyGLTF::TinyGLTF)
