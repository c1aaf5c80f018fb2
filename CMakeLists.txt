# For a ROS 2 workspace only (see package.xml): installs the description. Python users ignore it.
cmake_minimum_required(VERSION 3.16)
project(puma_head NONE)
find_package(ament_cmake REQUIRED)
install(DIRECTORY urdf DESTINATION share/${PROJECT_NAME})
ament_package()
