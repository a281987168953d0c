# [hardening] libFuzzer targets (TAGFORGE_BUILD_FUZZ=ON, clang only): build/bin/fuzz_<target>.
# Run one:  build-asan/bin/fuzz_spec -max_total_time=600 tests/fuzz/corpus/spec
# The replay executables (any compiler, registered with ctest) come from replay.cmake.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(STATUS "TAGFORGE_BUILD_FUZZ: ${CMAKE_CXX_COMPILER_ID} has no libFuzzer; only the corpus replay tests are built")
  return()
endif()
include(${CMAKE_CURRENT_LIST_DIR}/targets.cmake)

# Coverage feedback for the code under test: instrument tagforge's own libraries (third-party
# libraries stay uninstrumented).
foreach(lib tagforge_core tagforge_geometry tagforge_em tagforge_readout tagforge_design)
  target_compile_options(${lib} PRIVATE -fsanitize=fuzzer-no-link)
endforeach()

# The fabrication solid's one translation unit is CGAL templates (third-party code): compiling it
# with the sanitizers takes minutes, so in the sanitized build (always TAGFORGE_BUILD_FUZZ=ON) it
# is built plain, like the other third-party libraries. Documented in docs/hardening.md.
target_compile_options(tagforge_solid PRIVATE -fno-sanitize=all -g0)

foreach(t ${TAGFORGE_FUZZ_TARGETS})
  add_executable(fuzz_${t} fuzz_${t}.cpp)
  target_compile_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(fuzz_${t} PRIVATE ${TAGFORGE_FUZZ_LIBS_${t}} tagforge::warnings)
  target_include_directories(fuzz_${t} PRIVATE ${PROJECT_SOURCE_DIR})
endforeach()
