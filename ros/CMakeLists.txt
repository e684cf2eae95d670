# excov_ros: the ROS 1 node that drives OnboardExplorer, and the simulator
# as a robot for it (docs/ros.md). Built only where ROS 1's pkg-config
# files are found; the runtime and planner libraries never link ROS.
#
# Debian 12's ROS 1 headers do not compile as C++20 (their allocators'
# rebind), so the ROS translation units are C++17 and reach excov through
# a plain-struct header whose implementation is a C++20 library.
find_package(PkgConfig QUIET)
if(PKG_CONFIG_FOUND)
  pkg_check_modules(EXCOV_ROS1 QUIET IMPORTED_TARGET roscpp std_msgs sensor_msgs nav_msgs geometry_msgs
                    trajectory_msgs visualization_msgs tf2_ros tf2_msgs)
endif()
if(NOT EXCOV_ROS1_FOUND)
  message(STATUS "excov_ros: ROS 1 (roscpp, tf2_ros and the message packages, pkg-config) not found: not built")
  return()
endif()
message(STATUS "excov_ros: ROS 1 roscpp ${EXCOV_ROS1_roscpp_VERSION}: building the node")

# The C++20 side: excov's types behind plain structs.
add_library(excov_ros_explorer STATIC src/explorer_bridge.cpp)
target_include_directories(excov_ros_explorer PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
# PRIVATE: excov's C++20 requirement must not reach the C++17 node.
target_link_libraries(excov_ros_explorer PRIVATE excov::planner)

add_executable(excov_ros src/excov_ros_node.cpp)
target_link_libraries(excov_ros PRIVATE excov_ros_explorer PkgConfig::EXCOV_ROS1)
target_include_directories(excov_ros PRIVATE ${PROJECT_SOURCE_DIR}/tools/common)  # json_string.hpp (C++17 clean)
set_target_properties(excov_ros PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON)

if(NOT TARGET excov_sim_lib)
  message(STATUS "excov_ros: no simulator (EXCOV_TOOLS off): excov_ros_sim_bridge and its test not built")
  return()
endif()
add_library(excov_ros_sim_world STATIC src/sim_world.cpp)
target_include_directories(excov_ros_sim_world PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(excov_ros_sim_world PRIVATE excov_sim_lib)

add_executable(excov_ros_sim_bridge src/excov_ros_sim_bridge.cpp)
# excov_ros_explorer for camera_to_body: the mount it publishes on /tf_static is the node's.
target_link_libraries(excov_ros_sim_bridge PRIVATE excov_ros_sim_world excov_ros_explorer PkgConfig::EXCOV_ROS1)
set_target_properties(excov_ros_sim_bridge PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON)

if(EXCOV_TESTS)
  # The node and the simulator through a roscore (test/ros_two_rooms.sh);
  # skipped without roscore. The table is the suite's reference table.
  add_test(NAME ros_two_rooms
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test/ros_two_rooms.sh $<TARGET_FILE:excov_ros> $<TARGET_FILE:excov_ros_sim_bridge>
            ${PROJECT_BINARY_DIR}/tests/reference.excov ${PROJECT_SOURCE_DIR}/data/configs/reference.yaml
            ${CMAKE_CURRENT_BINARY_DIR}/ros_two_rooms $<TARGET_FILE:excov-sim>)
  set_tests_properties(ros_two_rooms PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300 FIXTURES_REQUIRED reference_table COST 30)
endif()

if(EXCOV_TESTS)
  # The excov side alone, no ROS (explorer_bridge.hpp against the simulator).
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_executable(test_explorer_bridge test/test_explorer_bridge.cpp)
  target_link_libraries(test_explorer_bridge PRIVATE excov_ros_explorer excov_sim_lib GTest::gtest_main)
  target_compile_definitions(test_explorer_bridge PRIVATE EXCOV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(test_explorer_bridge DISCOVERY_TIMEOUT 60
    PROPERTIES FIXTURES_REQUIRED reference_table ENVIRONMENT "EXCOV_REFERENCE_TABLE=${PROJECT_BINARY_DIR}/tests/reference.excov")
endif()
