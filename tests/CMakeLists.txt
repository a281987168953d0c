include(GoogleTest)

# Test code is mostly assertions and set-up around library calls (the libraries keep -O3): in
# Release it is compiled at -O1, which cuts its compile time by ~30 % (a third of a clean build on
# the 2-core CI machine) and leaves test run time unchanged. A test source that computes heavily
# itself (e.g. tests/em/ipo_reference.cpp) asks for -O3 back with tagforge_test_source_optimized().
option(TAGFORGE_TESTS_O1 "Compile the test code at -O1 in optimised builds" ON)

# One GoogleTest executable per layer: NAME, LIBS (linked privately) and SOURCES; every test gets
# TAGFORGE_SOURCE_DIR and is registered with ctest.
# TAGFORGE_SANITIZE_SUBSET (set by scripts/sanitize.sh): the sanitizer stage builds and registers
# only the executables marked SANITIZE, the tests that exercise parsing, I/O and memory (every
# parser end to end through the CLI, the bad-input corpus, captures, meshes, Gerbers), plus every
# fuzz corpus replay; the physics suites (em, readout, design, report, scale) run in the normal
# stage only. docs/hardening.md has the split and why.
option(TAGFORGE_SANITIZE_SUBSET "Build and register only the SANITIZE test executables (sanitizer stage)" OFF)
function(tagforge_add_tests name)
  cmake_parse_arguments(T "SANITIZE" "" "LIBS;SOURCES" ${ARGN})
  set(skip FALSE)
  if(TAGFORGE_SANITIZE_SUBSET AND NOT T_SANITIZE)
    set(skip TRUE)
  endif()
  if(skip)
    add_executable(${name} EXCLUDE_FROM_ALL ${T_SOURCES})
  else()
    add_executable(${name} ${T_SOURCES})
  endif()
  if(TAGFORGE_TESTS_O1)
    target_compile_options(${name} PRIVATE $<$<CONFIG:Release,RelWithDebInfo>:-O1>)
  endif()
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest_main tagforge::warnings)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE TAGFORGE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  if(NOT skip)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
  endif()
endfunction()

function(tagforge_test_source_optimized)
  if(TAGFORGE_TESTS_O1)
    set_source_files_properties(${ARGN} PROPERTIES COMPILE_OPTIONS $<$<CONFIG:Release,RelWithDebInfo>:-O3>)
  endif()
endfunction()

tagforge_add_tests(tagforge_tests_geometry SANITIZE
  LIBS tagforge::geometry tagforge::solid
  SOURCES
    geometry/units_test.cpp
    geometry/mesh_test.cpp
    geometry/generators_test.cpp
    geometry/cr_array_tag_test.cpp
    geometry/vaa_tag_test.cpp
    geometry/vaa_linear_tag_test.cpp
    geometry/solid_test.cpp
    geometry/mesh_io_test.cpp)

tagforge_add_tests(tagforge_tests_cli SANITIZE
  LIBS tagforge::core
  SOURCES
    cli/cli_test.cpp
    cli/ux_test.cpp)
target_compile_definitions(tagforge_tests_cli PRIVATE TAGFORGE_CLI="$<TARGET_FILE:tagforge>")
add_dependencies(tagforge_tests_cli tagforge)

tagforge_add_tests(tagforge_tests_em
  LIBS tagforge::em
  SOURCES
    em/po_test.cpp
    em/rcs_map_test.cpp
    em/sbr_test.cpp
    em/ipo_reference.cpp
    em/ipo_reciprocity_test.cpp
    em/cr_comparison_test.cpp
    em/po_solver_test.cpp
    em/fastmath_test.cpp
    em/sha256_test.cpp
    em/vaa_linear_test.cpp
    em/compare_test.cpp
    em/vaa_model_test.cpp)
tagforge_test_source_optimized(em/ipo_reference.cpp)
# [vaa] the linear VAA's CLI test runs `tagforge rcs` and compares with the solver called directly.
target_compile_definitions(tagforge_tests_em PRIVATE TAGFORGE_CLI="$<TARGET_FILE:tagforge>")
add_dependencies(tagforge_tests_em tagforge)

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
    readout/slant/dbscan_test.cpp
    readout/slant/rootmusic_test.cpp
    readout/slant/range_fft_test.cpp
    readout/slant/synth_test.cpp
    readout/slant/slant_test.cpp
    readout/slant/impairments_test.cpp
    readout/hardware/hardware_test.cpp
    readout/fsk/fsk_synth_test.cpp
    readout/fsk/fsk_process_test.cpp
    readout/fsk/localize_test.cpp
    readout/fsk/fsk_scenario_test.cpp
    readout/fsk/fsk_impairments_test.cpp
    readout/sar/sar_test.cpp)

# ---- [report] tests (report/) ----
tagforge_add_tests(tagforge_tests_report
  LIBS tagforge::report
  SOURCES
    report/svg_plot_test.cpp
    report/sections_test.cpp)
# The bundled example's design report rendered in headless Chromium (tests/report/render_test.py):
# PNG not blank, section headings, HTML parses, nothing external; bad input exits 2 with no file.
find_program(TAGFORGE_CHROMIUM NAMES chromium chromium-browser)
find_program(TAGFORGE_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(TAGFORGE_PYTHON3)
  add_test(NAME report_render_chromium
    COMMAND ${TAGFORGE_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/report/render_test.py
      --tagforge $<TARGET_FILE:tagforge> --source ${PROJECT_SOURCE_DIR}
      --work ${CMAKE_CURRENT_BINARY_DIR}/report_render --chromium "${TAGFORGE_CHROMIUM}")
  set_tests_properties(report_render_chromium PROPERTIES TIMEOUT 180)
endif()


# ---- [data] capture tests ----
tagforge_add_tests(tagforge_tests_capture SANITIZE
  LIBS tagforge::readout
  SOURCES
    readout/capture/capture_test.cpp)

tagforge_add_tests(tagforge_tests_capture_cli SANITIZE
  LIBS tagforge::core
  SOURCES
    cli/capture_cli_test.cpp)
target_compile_definitions(tagforge_tests_capture_cli PRIVATE TAGFORGE_CLI="$<TARGET_FILE:tagforge>")
add_dependencies(tagforge_tests_capture_cli tagforge)


# ---- [data] fabrication tests ----
tagforge_add_tests(tagforge_tests_fab SANITIZE
  LIBS tagforge::geometry tagforge::solid
  SOURCES
    geometry/fab_test.cpp
    geometry/vaa_hawkeye_board_test.cpp)
target_compile_definitions(tagforge_tests_fab PRIVATE TAGFORGE_CLI="$<TARGET_FILE:tagforge>")
add_dependencies(tagforge_tests_fab tagforge)


# ---- [scale] python and install tests ----
# The Python module's unittest script, on the interpreter the module was built for.
if(TAGFORGE_PYTHON_MODULE)
  add_test(NAME tagforge_python
    COMMAND ${TAGFORGE_PYTHON_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/python/test_tagforge.py -v)
  set_tests_properties(tagforge_python PROPERTIES TIMEOUT 120
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;TAGFORGE_SOURCE_DIR=${PROJECT_SOURCE_DIR};TAGFORGE_CLI=$<TARGET_FILE:tagforge>")
endif()
# cmake --install of this build into a fresh prefix, then examples/consumer configured, built and
# run against it (find_package(tagforge), tagforge::em).
set(tf_install_args -DBUILD_DIR=${CMAKE_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
  -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install_consumer_work "-DGENERATOR=${CMAKE_GENERATOR}"
  -DCXX=${CMAKE_CXX_COMPILER})
if(CMAKE_CXX_COMPILER_LAUNCHER)
  list(APPEND tf_install_args -DLAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER})
endif()
if(TAGFORGE_PYTHON_MODULE)
  list(APPEND tf_install_args -DPYTHON=${TAGFORGE_PYTHON_EXECUTABLE} -DPYTHON_DIR=${TAGFORGE_PYTHON_INSTALL_DIR})
endif()
add_test(NAME tagforge_install_consumer
  COMMAND ${CMAKE_COMMAND} ${tf_install_args} -P ${CMAKE_CURRENT_SOURCE_DIR}/install/install_consumer.cmake)
set_tests_properties(tagforge_install_consumer PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE)


# ---- [scale] MPI and resume tests ----
tagforge_add_tests(tagforge_tests_scale
  LIBS tagforge::em
  SOURCES
    scale/sweep_file_test.cpp
    scale/scale_cli_test.cpp)
target_compile_definitions(tagforge_tests_scale PRIVATE TAGFORGE_CLI="$<TARGET_FILE:tagforge>")
if(TAGFORGE_WITH_MPI AND MPI_CXX_FOUND AND MPIEXEC_EXECUTABLE)
  target_compile_definitions(tagforge_tests_scale PRIVATE TAGFORGE_MPIEXEC="${MPIEXEC_EXECUTABLE}")
endif()
add_dependencies(tagforge_tests_scale tagforge)


# ---- [hardening] tests ----

# Fuzz corpus replay (tests/fuzz/replay.cmake): fuzz_replay_<target>.
include(${CMAKE_CURRENT_SOURCE_DIR}/fuzz/replay.cmake)
tagforge_add_tests(tagforge_tests_hardening SANITIZE
  LIBS tagforge::em tagforge::geometry
  SOURCES
    hardening/bad_input_test.cpp
    hardening/determinism_test.cpp
    hardening/robustness_test.cpp
    hardening/mesh_isolation_test.cpp)
target_compile_definitions(tagforge_tests_hardening PRIVATE TAGFORGE_CLI="$<TARGET_FILE:tagforge>")
add_dependencies(tagforge_tests_hardening tagforge)

# ---- [calibrate] tagforge calibrate (readout/calibrate/, docs/calibrate.md) ----
tagforge_add_tests(tagforge_tests_calibrate
  LIBS tagforge::calibrate
  SOURCES
    readout/calibrate/calibrate_test.cpp)
tagforge_add_tests(tagforge_tests_calibrate_cli
  LIBS tagforge::core
  SOURCES
    cli/calibrate_cli_test.cpp)
target_compile_definitions(tagforge_tests_calibrate_cli PRIVATE TAGFORGE_CLI="$<TARGET_FILE:tagforge>")
add_dependencies(tagforge_tests_calibrate_cli tagforge)
