include(GoogleTest)

# Fast unit tests of the pure pieces and of the physics (label: unit).
file(GLOB unit_srcs CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/control/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/physics/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/cutting/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/sim/*.cpp)
add_executable(skyprune_unit_tests ${unit_srcs})
target_compile_options(skyprune_unit_tests PRIVATE ${SKYPRUNE_WARNINGS})
target_compile_definitions(skyprune_unit_tests PRIVATE SKYPRUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(skyprune_unit_tests PRIVATE skyprune_sim GTest::gtest_main)
gtest_discover_tests(skyprune_unit_tests PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)

# Off-screen rendering and video (label: render): need an EGL device (Mesa's llvmpipe will do).
file(GLOB render_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/render/*.cpp)
add_executable(skyprune_render_tests ${render_srcs})
target_compile_options(skyprune_render_tests PRIVATE ${SKYPRUNE_WARNINGS})
target_compile_definitions(skyprune_render_tests PRIVATE SKYPRUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(skyprune_render_tests PRIVATE skyprune_sim skyprune_render GTest::gtest_main)
add_dependencies(skyprune_render_tests skyprune_video)
gtest_discover_tests(skyprune_render_tests PROPERTIES LABELS render DISCOVERY_TIMEOUT 60)

# Whole-scenario checks (label: scenario): slower, each runs full closed-loop simulations.
file(GLOB scenario_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/scenarios/*.cpp)
if(scenario_srcs)
  add_executable(skyprune_scenario_tests ${scenario_srcs})
  target_compile_options(skyprune_scenario_tests PRIVATE ${SKYPRUNE_WARNINGS})
  target_compile_definitions(skyprune_scenario_tests PRIVATE
    SKYPRUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}" SKYPRUNE_BINARY="$<TARGET_FILE:skyprune>")
  target_link_libraries(skyprune_scenario_tests PRIVATE skyprune_sim GTest::gtest_main)
  add_dependencies(skyprune_scenario_tests skyprune)
  gtest_discover_tests(skyprune_scenario_tests PROPERTIES LABELS scenario TIMEOUT 600 DISCOVERY_TIMEOUT 60)
endif()

# No window system in the link: the binary must not pull Qt (OpenCV's highgui would).
add_test(NAME NoQtInTheSkypruneBinary
         COMMAND sh -c "! ldd '$<TARGET_FILE:skyprune>' '$<TARGET_FILE:skyprune_video>' | grep -qi 'libqt'")
set_tests_properties(NoQtInTheSkypruneBinary PROPERTIES LABELS render)

# Every shipped scenario is a test: `skyprune check` runs it and its checks decide (label scenario).
file(GLOB shipped_scenarios CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/scenarios/*.yaml)
foreach(scn ${shipped_scenarios})
  get_filename_component(scn_name ${scn} NAME_WE)
  add_test(NAME scenario.${scn_name}
           COMMAND $<TARGET_FILE:skyprune> check ${scn} --out ${CMAKE_CURRENT_BINARY_DIR}/scenario_runs)
  set_tests_properties(scenario.${scn_name} PROPERTIES LABELS scenario TIMEOUT 300)
endforeach()
