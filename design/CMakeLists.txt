add_library(tagforge_design
  requirements.cpp
  cr_size.cpp
  side_ratio.cpp
  cr_edge.cpp
  pitch.cpp
  array_size.cpp
  framing.cpp
  design.cpp
  rules/check.cpp
  rules/cr_size.cpp
  rules/pitch.cpp
  rules/overlap.cpp
  rules/operating_range.cpp
  rules/link_budget.cpp
  rules/framing.cpp
  rules/footprint.cpp
  rules/height.cpp
  rules/solid.cpp
  rules/readout.cpp
  output.cpp
  junit.cpp)
add_library(tagforge::design ALIAS tagforge_design)
target_link_libraries(tagforge_design PUBLIC tagforge::em tagforge::geometry tagforge::readout tagforge::core tagforge::solid
  PRIVATE tagforge::warnings)
