add_executable(tagforge
  main.cpp
  json_out.cpp
  cmd_mesh.cpp
  cmd_info.cpp
  input.cpp)
target_link_libraries(tagforge PRIVATE tagforge::geometry tagforge::solid CLI11::CLI11 tagforge::warnings)
