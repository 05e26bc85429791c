# urdf/: arms read from and written as URDF (liburdfdom, the parser ROS uses). A configuration
# edge like the arm JSON files: it allocates and throws, and nothing in the motion path calls it.
find_package(urdfdom REQUIRED)
add_library(ik6r_urdf src/urdf_import.cpp src/urdf_export.cpp src/arm_source.cpp src/mesh_urls.cpp)
add_library(ik6r::urdf ALIAS ik6r_urdf)
target_include_directories(ik6r_urdf PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(ik6r_urdf PUBLIC ik6r::arm_description PRIVATE urdfdom::urdfdom_model)
ik6r_strict_warnings(ik6r_urdf)
