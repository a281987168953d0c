add_executable(tagforge
  main.cpp
  json_out.cpp
  cmd_mesh.cpp
  cmd_info.cpp
  cmd_rcs.cpp
  cmd_design.cpp
  cmd_compare.cpp
  cmd_check.cpp
  cmd_readout.cpp
  cmd_sar.cpp
  cmd_report.cpp
  cmd_simulate.cpp
  cmd_fab.cpp
  input.cpp
  limits.cpp)
tagforge_glue_o1(tagforge)
target_link_libraries(tagforge PRIVATE tagforge::geometry tagforge::solid tagforge::em tagforge::design tagforge::readout tagforge::report CLI11::CLI11 tagforge::warnings)
