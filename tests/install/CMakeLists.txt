# A project of its own that uses an installed ik6r, as a user's would: find_package(ik6r)
# and ik6r::solver, nothing from the source tree but the example's own .cpp file.
cmake_minimum_required(VERSION 3.22)
project(ik6r-consumer LANGUAGES CXX)
find_package(ik6r 0.1 REQUIRED)
add_executable(forward_kinematics ${IK6R_EXAMPLE_DIR}/forward_kinematics.cpp)
target_link_libraries(forward_kinematics PRIVATE ik6r::solver)
add_executable(track_circle ${IK6R_EXAMPLE_DIR}/track_circle.cpp)
target_link_libraries(track_circle PRIVATE ik6r::solver)
