add_library(tagforge_report
  svg_plot.cpp
  document.cpp
  sec_common.cpp
  sec_tag.cpp
  sec_design.cpp
  sec_rcs.cpp
  sec_tradeoff.cpp
  sec_readability.cpp
  sec_rules.cpp
  sec_slant.cpp
  sec_fsk.cpp
  sec_sar.cpp
  report.cpp)
add_library(tagforge::report ALIAS tagforge_report)
target_link_libraries(tagforge_report PUBLIC tagforge::design tagforge::em tagforge::geometry tagforge::readout tagforge::core
  PRIVATE tagforge::warnings)
