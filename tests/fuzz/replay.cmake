# [hardening] Corpus replay: every fuzz target also built as a normal executable
# (tests/fuzz/replay_main.cpp runs LLVMFuzzerTestOneInput on every file of its corpus folder),
# registered with ctest as fuzz_replay_<target>. Included from tests/CMakeLists.txt.
include(${CMAKE_CURRENT_LIST_DIR}/targets.cmake)
foreach(t ${TAGFORGE_FUZZ_TARGETS})
  add_executable(fuzz_replay_${t} ${CMAKE_CURRENT_LIST_DIR}/fuzz_${t}.cpp ${CMAKE_CURRENT_LIST_DIR}/replay_main.cpp)
  target_link_libraries(fuzz_replay_${t} PRIVATE ${TAGFORGE_FUZZ_LIBS_${t}} tagforge::warnings)
  target_include_directories(fuzz_replay_${t} PRIVATE ${PROJECT_SOURCE_DIR})
  add_test(NAME fuzz_replay_${t} COMMAND fuzz_replay_${t} ${CMAKE_CURRENT_LIST_DIR}/corpus/${t})
  set_tests_properties(fuzz_replay_${t} PROPERTIES LABELS "hardening;fuzz" TIMEOUT 120)
endforeach()
