add_library(tagforge_core
  error.cpp
  units.cpp
  json_reader.cpp
  atomic_file.cpp
  sha256.cpp
  log.cpp
  mpi.cpp
  checkpoint.cpp
  xml.cpp
  output_path.cpp
  progress.cpp)
add_library(tagforge::core ALIAS tagforge_core)
target_include_directories(tagforge_core PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<BUILD_INTERFACE:${CMAKE_BINARY_DIR}/generated> $<INSTALL_INTERFACE:include>)
target_link_libraries(tagforge_core PUBLIC nlohmann_json::nlohmann_json Eigen3::Eigen PRIVATE tagforge::warnings)
target_link_libraries(tagforge_core PRIVATE OpenMP::OpenMP_CXX)
# Only mpi.cpp includes <mpi.h>; the rest of the code sees core/mpi.h (1 rank without MPI).
if(TAGFORGE_WITH_MPI AND MPI_CXX_FOUND)
  target_link_libraries(tagforge_core PRIVATE MPI::MPI_CXX)
  set_source_files_properties(mpi.cpp PROPERTIES COMPILE_DEFINITIONS TAGFORGE_HAVE_MPI=1)
  message(STATUS "tagforge: MPI ${MPI_CXX_VERSION} found: sweeps split across ranks")
else()
  set_source_files_properties(mpi.cpp PROPERTIES COMPILE_DEFINITIONS TAGFORGE_HAVE_MPI=0)
  message(STATUS "tagforge: building without MPI (one rank)")
endif()
