# Builds the example against an installed excov:
#   cmake -S examples/embed -B build-embed -DCMAKE_PREFIX_PATH=/where/excov/is/installed
cmake_minimum_required(VERSION 3.18)
project(excov_embed_example CXX)
find_package(excov 0.2 REQUIRED)
add_executable(embed main.cpp)
target_link_libraries(embed PRIVATE excov::planner)
