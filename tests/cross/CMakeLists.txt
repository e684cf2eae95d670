add_executable(runtime_golden runtime_golden.cpp)
target_link_libraries(runtime_golden PRIVATE excov::runtime)
