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
                    trajectory_msgs visualization_msgs tf2_ros tf2_msgs roslz4)
endif()
if(NOT EXCOV_ROS1_FOUND)
  message(STATUS "excov_ros: ROS 1 (roscpp, tf2_ros and the message packages, pkg-config) not found: not built")
  return()
endif()
# rosbag's C++ API (librosbag-storage-dev). Not through pkg-config:
# Debian 12's rosbag_storage.pc requires a pluginlib.pc that its
# pluginlib-dev (ROS 2's, headers one level down, with class_loader,
# rcpputils, rcutils and ament_index_cpp) does not ship; bag.h includes
# those headers, none of their libraries is linked.
find_library(EXCOV_ROSBAG_STORAGE rosbag_storage)
find_library(EXCOV_CONSOLE_BRIDGE console_bridge)
set(EXCOV_ROSBAG_INCLUDES)
set(EXCOV_ROSBAG_MISSING)
foreach(pair "rosbag/bag.h;." "pluginlib/class_loader.hpp;pluginlib" "class_loader/class_loader.hpp;class_loader"
        "rcpputils/shared_library.hpp;rcpputils" "rcutils/types.h;rcutils" "ament_index_cpp/get_resource.hpp;ament_index_cpp")
  list(GET pair 0 header)
  list(GET pair 1 suffix)
  string(MAKE_C_IDENTIFIER "EXCOV_INC_${header}" var)
  find_path(${var} ${header} PATH_SUFFIXES ${suffix})
  if(${var})
    list(APPEND EXCOV_ROSBAG_INCLUDES ${${var}})
  else()
    list(APPEND EXCOV_ROSBAG_MISSING ${header})
  endif()
endforeach()
if(NOT EXCOV_ROSBAG_STORAGE OR NOT EXCOV_CONSOLE_BRIDGE OR EXCOV_ROSBAG_MISSING)
  message(STATUS "excov_ros: rosbag's C++ API (librosbag-storage-dev; missing: ${EXCOV_ROSBAG_MISSING}) not found: not built")
  return()
endif()
find_package(Boost REQUIRED COMPONENTS filesystem)
add_library(excov_ros_rosbag INTERFACE)
target_include_directories(excov_ros_rosbag SYSTEM INTERFACE ${EXCOV_ROSBAG_INCLUDES})
target_link_libraries(excov_ros_rosbag INTERFACE ${EXCOV_ROSBAG_STORAGE} ${EXCOV_CONSOLE_BRIDGE} Boost::filesystem)
message(STATUS "excov_ros: ROS 1 roscpp ${EXCOV_ROS1_roscpp_VERSION}: building the node")

# The C++20 side: excov's types behind plain structs.
add_library(excov_ros_explorer STATIC src/explorer_bridge.cpp)
target_include_directories(excov_ros_explorer PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
# PRIVATE: excov's C++20 requirement must not reach the C++17 node.
target_link_libraries(excov_ros_explorer PRIVATE excov::planner)

add_executable(excov_ros src/excov_ros_node.cpp)
target_link_libraries(excov_ros PRIVATE excov_ros_explorer excov_ros_rosbag PkgConfig::EXCOV_ROS1)
target_include_directories(excov_ros PRIVATE ${PROJECT_SOURCE_DIR}/tools/common)  # json_string.hpp (C++17 clean)
set_target_properties(excov_ros PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON)

# A catkin-style install (component excov_ros): the binaries in
# lib/excov_ros, package.xml, launch/ and rviz/ in share/excov_ros, and
# catkin's workspace marker .catkin at the prefix, which makes catkin_find
# (rosrun, roslaunch) search its lib/ when the prefix is on
# CMAKE_PREFIX_PATH (Debian's adds /usr itself).
install(TARGETS excov_ros RUNTIME DESTINATION lib/excov_ros COMPONENT excov_ros)
install(FILES package.xml DESTINATION share/excov_ros COMPONENT excov_ros)
install(DIRECTORY launch rviz DESTINATION share/excov_ros COMPONENT excov_ros)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/catkin_marker "")
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/catkin_marker DESTINATION . RENAME .catkin COMPONENT excov_ros)

if(NOT TARGET excov_sim_lib)
  message(STATUS "excov_ros: no simulator (EXCOV_TOOLS off): excov_ros_sim_bridge and its test not built")
  return()
endif()
add_library(excov_ros_sim_world STATIC src/sim_world.cpp)
target_include_directories(excov_ros_sim_world PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(excov_ros_sim_world PRIVATE excov_sim_lib)

add_executable(excov_ros_sim_bridge src/excov_ros_sim_bridge.cpp)
# excov_ros_explorer for camera_to_body: the mount it publishes on /tf_static is the node's.
target_link_libraries(excov_ros_sim_bridge PRIVATE excov_ros_sim_world excov_ros_explorer excov_ros_rosbag PkgConfig::EXCOV_ROS1)
set_target_properties(excov_ros_sim_bridge PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON)
install(TARGETS excov_ros_sim_bridge RUNTIME DESTINATION lib/excov_ros COMPONENT excov_ros)

if(EXCOV_TESTS)
  # The node and the simulator through a roscore (test/ros_two_rooms.sh);
  # skipped without roscore. The table is the suite's reference table.
  add_test(NAME ros_two_rooms
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test/ros_two_rooms.sh $<TARGET_FILE:excov_ros> $<TARGET_FILE:excov_ros_sim_bridge>
            ${PROJECT_BINARY_DIR}/tests/reference.excov ${PROJECT_SOURCE_DIR}/data/configs/reference.yaml
            ${CMAKE_CURRENT_BINARY_DIR}/ros_two_rooms $<TARGET_FILE:excov-sim>)
  set_tests_properties(ros_two_rooms PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300 FIXTURES_REQUIRED reference_table COST 30)
  # The install (package.xml, launch file, rviz config) as rospack, rosrun
  # and roslaunch see it, without a GUI or a roscore.
  add_test(NAME ros_install
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test/ros_install.sh ${PROJECT_BINARY_DIR} ${CMAKE_CURRENT_BINARY_DIR}/ros_install
            ${PROJECT_VERSION})
  set_tests_properties(ros_install PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120)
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
