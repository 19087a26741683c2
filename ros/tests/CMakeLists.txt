# The ROS bridge's tests: unit tests of the mapping, the session and the messages, and the integration test
# against a real roscore on loopback. Without the ROS packages the integration test reports itself skipped.
if(NOT MCRSIM_ROS_FOUND)
  add_test(NAME ros_bridge_integration
           COMMAND sh -c "echo 'skipped: mcrsim ros is not built (the ROS 1 packages were not found, or MCRSIM_WITH_ROS is off; scripts/install-deps.sh installs them)'; exit 77")
  set_tests_properties(ros_bridge_integration PROPERTIES SKIP_RETURN_CODE 77)
  return()
endif()
mcrsim_add_test(test_ros SOURCES test_teleop.cpp DEPS mcrsim_ros)
mcrsim_add_test(test_ros_messages SOURCES test_messages.cpp DEPS mcrsim_ros)
set_target_properties(test_ros_messages PROPERTIES CXX_STANDARD 17)  # ROS 1 message headers (session.hpp)
# Debian's python3, which sees rospy and the message modules of the Debian packages.
find_program(MCRSIM_ROS_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
find_program(MCRSIM_ROS_PYTHON NAMES python3)
add_test(NAME ros_bridge_integration
         COMMAND ${MCRSIM_ROS_PYTHON} -m pytest -q -s -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/test_bridge.py)
set_tests_properties(ros_bridge_integration PROPERTIES
  TIMEOUT 180 SKIP_RETURN_CODE 77
  ENVIRONMENT "MCRSIM=$<TARGET_FILE:mcrsim_cli>;MCRSIM_SOURCE_DIR=${PROJECT_SOURCE_DIR};LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp")
