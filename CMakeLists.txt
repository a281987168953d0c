cmake_minimum_required(VERSION 3.25)
project(tagforge VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(TAGFORGE_BUILD_TESTS "Build the GoogleTest suite" ON)
option(TAGFORGE_BUILD_BENCH "Build the Google Benchmark program" ON)
option(TAGFORGE_WERROR "Treat warnings as errors" OFF)
option(TAGFORGE_BUILD_PYTHON "Build the Python module (pybind11)" ON)
option(TAGFORGE_WITH_MPI "Split sweeps across MPI ranks when MPI is found" ON)
option(TAGFORGE_BUILD_FUZZ "Build the libFuzzer targets (clang only)" OFF)
# The CLI commands and the Python bindings are glue (argument parsing, JSON, conversions) around
# the libraries, which keep -O3; at -O1 they compile ~35 % faster (CLI11 and pybind11 are
# header-only) with no effect on run time. Off: everything at the build type's level.
option(TAGFORGE_GLUE_O1 "Compile the CLI and Python binding glue at -O1 in optimised builds" ON)
function(tagforge_glue_o1 target)
  if(TAGFORGE_GLUE_O1)
    target_compile_options(${target} PRIVATE $<$<CONFIG:Release,RelWithDebInfo>:-O1>)
  endif()
endfunction()

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(embree 3 REQUIRED)
find_package(assimp REQUIRED)
find_package(CGAL REQUIRED)
find_package(OpenMP REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(CLI11 REQUIRED)
# [scale] MPI: optional; without it (or with the option off) every run is one rank (core/mpi.h).
if(TAGFORGE_WITH_MPI)
  find_package(MPI COMPONENTS CXX)
endif()

# Warnings live in one INTERFACE target that every tagforge target links privately.
add_library(tagforge_warnings INTERFACE)
add_library(tagforge::warnings ALIAS tagforge_warnings)
target_compile_options(tagforge_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
  -Wno-sign-conversion $<$<BOOL:${TAGFORGE_WERROR}>:-Werror>)

configure_file(core/version.h.in ${CMAKE_BINARY_DIR}/generated/tagforge/version.h @ONLY)

add_subdirectory(core)
add_subdirectory(geometry)
add_subdirectory(em)
add_subdirectory(readout)
add_subdirectory(design)
add_subdirectory(report)
add_subdirectory(cli)

# [scale] Python module
if(TAGFORGE_BUILD_PYTHON)
  add_subdirectory(python)
endif()

# [scale] install rules and the CMake package (cmake --install; find_package(tagforge))
include(cmake/install.cmake)

# [hardening] fuzz targets
if(TAGFORGE_BUILD_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

if(TAGFORGE_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(TAGFORGE_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
