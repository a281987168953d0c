add_library(tagforge_readout
  radar.cpp)
add_library(tagforge::readout ALIAS tagforge_readout)
target_link_libraries(tagforge_readout PUBLIC tagforge::core PRIVATE tagforge::warnings)
