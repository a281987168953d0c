# A project outside tagforge that uses an installed copy:
#   cmake --install build --prefix /opt/tagforge
#   cmake -S examples/consumer -B consumer-build -DCMAKE_PREFIX_PATH=/opt/tagforge && cmake --build consumer-build
#   consumer-build/plate_rcs
cmake_minimum_required(VERSION 3.25)
project(tagforge_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(tagforge 0.1 REQUIRED)

add_executable(plate_rcs plate_rcs.cpp)
target_link_libraries(plate_rcs PRIVATE tagforge::em)
