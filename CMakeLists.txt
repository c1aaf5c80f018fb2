# The ROS 2 package (see package.xml): installs the description, the launch files and the RViz
# view, and registers test/ with ament. Python users ignore it. Build with Debian's Python:
#   colcon build --cmake-args -DPython3_EXECUTABLE=/usr/bin/python3
cmake_minimum_required(VERSION 3.16)
project(puma_head NONE)
find_package(ament_cmake REQUIRED)
install(DIRECTORY urdf launch rviz DESTINATION share/${PROJECT_NAME})

if(BUILD_TESTING)
  find_package(ament_cmake_pytest REQUIRED)
  # xacro for every arm x head choice, then check_urdf on it and on each shipped URDF
  ament_add_pytest_test(description test/test_description.py
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
    TIMEOUT 300)
endif()

ament_package()
