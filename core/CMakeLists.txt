add_library(tagforge_core
  error.cpp
  units.cpp
  json_reader.cpp
  atomic_file.cpp
  sha256.cpp
  log.cpp)
add_library(tagforge::core ALIAS tagforge_core)
target_include_directories(tagforge_core PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<BUILD_INTERFACE:${CMAKE_BINARY_DIR}/generated> $<INSTALL_INTERFACE:include>)
target_link_libraries(tagforge_core PUBLIC nlohmann_json::nlohmann_json Eigen3::Eigen PRIVATE tagforge::warnings)
