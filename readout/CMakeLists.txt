find_package(PkgConfig REQUIRED)
pkg_check_modules(FFTW3 REQUIRED IMPORTED_TARGET fftw3)
pkg_check_modules(MATIO REQUIRED IMPORTED_TARGET matio)
find_package(nanoflann REQUIRED)

add_library(tagforge_readout
  radar.cpp
  hardware/antenna.cpp
  hardware/phase_noise.cpp
  hardware/receiver.cpp
  hardware/impairments.cpp
  hardware/channels.cpp
  hardware/tag_as_built.cpp
  hardware/ground.cpp
  slant/rootmusic.cpp
  slant/range_fft.cpp
  slant/dbscan.cpp
  slant/scene.cpp
  slant/synth.cpp
  slant/slant.cpp
  slant/readability.cpp
  slant/direct.cpp
  fsk/fsk_radar.cpp
  fsk/fsk_synth.cpp
  fsk/fsk_impairments.cpp
  fsk/fsk_process.cpp
  fsk/localize.cpp
  fsk/fsk_scenario.cpp
  sar/sar.cpp
  capture/capture.cpp
  capture/capture_ti.cpp
  capture/capture_tinyrad.cpp
  capture/capture_neutral.cpp)
add_library(tagforge::readout ALIAS tagforge_readout)
target_link_libraries(tagforge_readout PUBLIC tagforge::core tagforge::geometry tagforge::em Eigen3::Eigen
  PRIVATE tagforge::warnings PkgConfig::FFTW3 PkgConfig::MATIO nanoflann::nanoflann OpenMP::OpenMP_CXX)

# `tagforge calibrate` (readout/calibrate/, docs/calibrate.md): its own target so that Ceres is
# linked only where the fit is used.
find_package(Ceres REQUIRED)
add_library(tagforge_calibrate
  calibrate/parameters.cpp
  calibrate/table.cpp
  calibrate/manifest.cpp
  calibrate/link_snr.cpp
  calibrate/slant_mc.cpp
  calibrate/fsk_mc.cpp
  calibrate/fit.cpp)
add_library(tagforge::calibrate ALIAS tagforge_calibrate)
target_link_libraries(tagforge_calibrate PUBLIC tagforge::readout PRIVATE tagforge::warnings Ceres::ceres)
