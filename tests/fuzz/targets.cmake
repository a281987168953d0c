# [hardening] The fuzz targets: one source each (LLVMFuzzerTestOneInput), the libraries it needs.
# Included by tests/fuzz/CMakeLists.txt (libFuzzer binaries, clang) and by tests/fuzz/replay.cmake
# (the same sources with replay_main.cpp, any compiler, registered with ctest).
set(TAGFORGE_FUZZ_TARGETS spec requirements mesh rcs_map slant_scene fsk_scenario sar_scenario)
set(TAGFORGE_FUZZ_LIBS_spec tagforge::geometry)
set(TAGFORGE_FUZZ_LIBS_requirements tagforge::design)
set(TAGFORGE_FUZZ_LIBS_mesh tagforge::geometry)
set(TAGFORGE_FUZZ_LIBS_rcs_map tagforge::em)
set(TAGFORGE_FUZZ_LIBS_slant_scene tagforge::readout)
set(TAGFORGE_FUZZ_LIBS_fsk_scenario tagforge::readout)
set(TAGFORGE_FUZZ_LIBS_sar_scenario tagforge::readout)
