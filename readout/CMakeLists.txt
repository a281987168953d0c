find_package(PkgConfig REQUIRED)
pkg_check_modules(FFTW3 REQUIRED IMPORTED_TARGET fftw3)
pkg_check_modules(MATIO REQUIRED IMPORTED_TARGET matio)
find_package(nanoflann REQUIRED)

add_library(tagforge_readout
  radar.cpp
  rootmusic.cpp
  range_fft.cpp
  dbscan.cpp
  scene.cpp
  synth.cpp
  slant.cpp
  readability.cpp
  direct.cpp
  fsk_radar.cpp
  fsk_synth.cpp
  fsk_process.cpp
  localize.cpp
  fsk_scenario.cpp
  sar.cpp
  capture.cpp
  capture_ti.cpp
  capture_tinyrad.cpp
  capture_neutral.cpp)
add_library(tagforge::readout ALIAS tagforge_readout)
target_link_libraries(tagforge_readout PUBLIC tagforge::core tagforge::geometry tagforge::em Eigen3::Eigen
  PRIVATE tagforge::warnings PkgConfig::FFTW3 PkgConfig::MATIO nanoflann::nanoflann OpenMP::OpenMP_CXX)
