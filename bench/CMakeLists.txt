add_executable(tagforge_bench geometry_bench.cpp)
target_link_libraries(tagforge_bench PRIVATE tagforge::geometry tagforge::solid benchmark::benchmark_main tagforge::warnings)
