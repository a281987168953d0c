include(GoogleTest)

# One GoogleTest executable per layer: NAME, LIBS (linked privately) and SOURCES; every test gets
# TAGFORGE_SOURCE_DIR and is registered with ctest.
function(tagforge_add_tests name)
  cmake_parse_arguments(T "" "" "LIBS;SOURCES" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest_main tagforge::warnings)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE TAGFORGE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

tagforge_add_tests(tagforge_tests_geometry
  LIBS tagforge::geometry tagforge::solid
  SOURCES
    geometry/units_test.cpp
    geometry/mesh_test.cpp
    geometry/generators_test.cpp
    geometry/cr_array_tag_test.cpp
    geometry/vaa_tag_test.cpp
    geometry/solid_test.cpp
    geometry/mesh_io_test.cpp)

tagforge_add_tests(tagforge_tests_cli
  LIBS tagforge::core
  SOURCES
    cli/cli_test.cpp)
target_compile_definitions(tagforge_tests_cli PRIVATE TAGFORGE_CLI="$<TARGET_FILE:tagforge>")
add_dependencies(tagforge_tests_cli tagforge)

tagforge_add_tests(tagforge_tests_em
  LIBS tagforge::em
  SOURCES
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

tagforge_add_tests(tagforge_tests_design
  LIBS tagforge::design
  SOURCES
    design/radar_test.cpp
    design/requirements_test.cpp
    design/steps_test.cpp
    design/design_test.cpp
    design/rules_test.cpp)

tagforge_add_tests(tagforge_tests_readout
  LIBS tagforge::readout
  SOURCES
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

# ---- [report] tests (report/) ----


# ---- [data] capture tests ----


# ---- [data] fabrication tests ----


# ---- [scale] python and install tests ----


# ---- [scale] MPI and resume tests ----


# ---- [hardening] tests ----

# Fuzz corpus replay (tests/fuzz/replay.cmake): fuzz_replay_<target>.
include(${CMAKE_CURRENT_SOURCE_DIR}/fuzz/replay.cmake)
tagforge_add_tests(tagforge_tests_hardening
  LIBS tagforge::em tagforge::geometry
  SOURCES
    hardening/bad_input_test.cpp
    hardening/determinism_test.cpp
    hardening/robustness_test.cpp)
target_compile_definitions(tagforge_tests_hardening PRIVATE TAGFORGE_CLI="$<TARGET_FILE:tagforge>")
add_dependencies(tagforge_tests_hardening tagforge)
