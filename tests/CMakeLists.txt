include(GoogleTest)

add_executable(tagforge_tests_geometry
  geometry/units_test.cpp
  geometry/mesh_test.cpp
  geometry/generators_test.cpp
  geometry/cr_array_tag_test.cpp
  geometry/vaa_tag_test.cpp
  geometry/solid_test.cpp
  geometry/mesh_io_test.cpp)
target_link_libraries(tagforge_tests_geometry PRIVATE tagforge::geometry tagforge::solid
  GTest::gtest_main tagforge::warnings)
target_include_directories(tagforge_tests_geometry PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(tagforge_tests_geometry PRIVATE
  TAGFORGE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(tagforge_tests_geometry DISCOVERY_TIMEOUT 60)

add_executable(tagforge_tests_cli cli/cli_test.cpp)
target_link_libraries(tagforge_tests_cli PRIVATE tagforge::core GTest::gtest_main tagforge::warnings)
target_include_directories(tagforge_tests_cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(tagforge_tests_cli PRIVATE
  TAGFORGE_CLI="$<TARGET_FILE:tagforge>"
  TAGFORGE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(tagforge_tests_cli tagforge)
gtest_discover_tests(tagforge_tests_cli DISCOVERY_TIMEOUT 60)

add_executable(tagforge_tests_em
  em/po_test.cpp
  em/rcs_map_test.cpp
  em/sbr_test.cpp
  em/cr_comparison_test.cpp
  em/po_solver_test.cpp
  em/fastmath_test.cpp
  em/sha256_test.cpp
  em/vaa_linear_test.cpp
  em/compare_test.cpp
  em/vaa_model_test.cpp)
target_link_libraries(tagforge_tests_em PRIVATE tagforge::em GTest::gtest_main tagforge::warnings)
target_include_directories(tagforge_tests_em PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(tagforge_tests_em PRIVATE TAGFORGE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(tagforge_tests_em DISCOVERY_TIMEOUT 60)

add_executable(tagforge_tests_design
  design/radar_test.cpp
  design/requirements_test.cpp
  design/steps_test.cpp
  design/design_test.cpp
  design/rules_test.cpp)
target_link_libraries(tagforge_tests_design PRIVATE tagforge::design GTest::gtest_main tagforge::warnings)
target_include_directories(tagforge_tests_design PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(tagforge_tests_design PRIVATE TAGFORGE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(tagforge_tests_design DISCOVERY_TIMEOUT 60)

add_executable(tagforge_tests_readout
  readout/dbscan_test.cpp
  readout/rootmusic_test.cpp
  readout/range_fft_test.cpp
  readout/synth_test.cpp
  readout/slant_test.cpp
  readout/fsk_synth_test.cpp
  readout/fsk_process_test.cpp
  readout/localize_test.cpp
  readout/fsk_scenario_test.cpp
  readout/sar_test.cpp)
target_link_libraries(tagforge_tests_readout PRIVATE tagforge::readout GTest::gtest_main tagforge::warnings)
target_include_directories(tagforge_tests_readout PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(tagforge_tests_readout PRIVATE TAGFORGE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(tagforge_tests_readout DISCOVERY_TIMEOUT 60)
