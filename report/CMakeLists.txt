add_library(tagforge_report
  report.cpp)
add_library(tagforge::report ALIAS tagforge_report)
target_link_libraries(tagforge_report PUBLIC tagforge::design tagforge::em tagforge::geometry tagforge::readout tagforge::core
  PRIVATE tagforge::warnings)
