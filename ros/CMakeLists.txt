# The ROS 1 bridge (`mcrsim ros`), on Debian's ROS packages, found through their pkg-config files. Built only
# when they are all found; MCRSIM_ROS_FOUND tells the app and the tests.
set(MCRSIM_ROS_MODULES roscpp tf2_ros geometry_msgs nav_msgs sensor_msgs visualization_msgs std_msgs std_srvs)
find_package(PkgConfig QUIET)
if(PKG_CONFIG_FOUND AND NOT (MCRSIM_ONLY AND NOT "sim" IN_LIST MCRSIM_ONLY))
  pkg_check_modules(MCRSIM_ROS QUIET IMPORTED_TARGET ${MCRSIM_ROS_MODULES})
endif()
if(NOT MCRSIM_ROS_FOUND)
  message(STATUS "ROS 1 packages (${MCRSIM_ROS_MODULES}) not found: `mcrsim ros` is not built (scripts/install-deps.sh installs them)")
  set(MCRSIM_ROS_FOUND FALSE PARENT_SCOPE)
  return()
endif()
message(STATUS "ROS 1 found (roscpp ${MCRSIM_ROS_roscpp_VERSION}): building `mcrsim ros`")
set(MCRSIM_ROS_FOUND TRUE PARENT_SCOPE)

# Debian's ROS 1 message headers do not compile as C++20 (they name std::allocator<void>::rebind): the node and
# the message conversions are C++17 and reach the simulation through session.hpp, which the C++20 part implements.
add_library(mcrsim_ros_session STATIC session.cpp teleop.cpp)
target_include_directories(mcrsim_ros_session PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mcrsim_ros_session PUBLIC mcrsim::mcrsim fmt::fmt PRIVATE mcrsim_flags)
add_library(mcrsim_ros STATIC node.cpp messages.cpp)
set_target_properties(mcrsim_ros PROPERTIES CXX_STANDARD 17)
target_link_libraries(mcrsim_ros PUBLIC mcrsim_ros_session PkgConfig::MCRSIM_ROS PRIVATE mcrsim_flags)

# A ROS package folder for roslaunch and rviz: `$(find mcrsim)` resolves to build/ros once ROS_PACKAGE_PATH
# names it; it links the launch files, the RViz configuration, the scenes and the executable.
set(MCRSIM_ROS_PACKAGE ${CMAKE_BINARY_DIR}/ros)
file(MAKE_DIRECTORY ${MCRSIM_ROS_PACKAGE}/bin)
configure_file(package.xml.in ${MCRSIM_ROS_PACKAGE}/package.xml @ONLY)
foreach(link launch rviz)
  file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR}/${link} ${MCRSIM_ROS_PACKAGE}/${link} SYMBOLIC)
endforeach()
file(CREATE_LINK ${CMAKE_SOURCE_DIR}/scenes ${MCRSIM_ROS_PACKAGE}/scenes SYMBOLIC)
file(CREATE_LINK ${CMAKE_BINARY_DIR}/apps/mcrsim/mcrsim ${MCRSIM_ROS_PACKAGE}/bin/mcrsim SYMBOLIC)
