add_library(tagforge_design
  requirements.cpp
  cr_size.cpp
  side_ratio.cpp
  pitch.cpp
  array_size.cpp
  framing.cpp
  design.cpp)
add_library(tagforge::design ALIAS tagforge_design)
target_link_libraries(tagforge_design PUBLIC tagforge::em tagforge::geometry tagforge::readout tagforge::core
  PRIVATE tagforge::warnings)
