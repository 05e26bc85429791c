# backend/: the server (ik6r-server), the REST/WS API, the supervisor, and the CLI (ik6r).
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(nlohmann_json REQUIRED)

# Boundary conversions between the wire's pose forms and the solver's Pose (Eigen).
add_library(ik6r_pose_convert src/pose_convert.cpp)
add_library(ik6r::pose_convert ALIAS ik6r_pose_convert)
target_include_directories(ik6r_pose_convert PUBLIC include)
target_link_libraries(ik6r_pose_convert PUBLIC ik6r::solver Eigen3::Eigen)
ik6r_strict_warnings(ik6r_pose_convert)

add_subdirectory(cli)
