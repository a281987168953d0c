add_executable(tagforge_bench geometry_bench.cpp em_bench.cpp rootmusic_bench.cpp slant_bench.cpp fsk_bench.cpp sar_bench.cpp
  memory_bench.cpp)
target_link_libraries(tagforge_bench PRIVATE tagforge::geometry tagforge::solid tagforge::em tagforge::readout OpenMP::OpenMP_CXX benchmark::benchmark_main tagforge::warnings)
