# backend/wire: what goes over the wire. The pose forms a user writes (quaternion, RPY, matrix)
# and their checks, without JSON (the CLI and the supervisor use them too), and the JSON codec:
# one parser per input shape, one writer per output shape, the state message, OpenAPI.

# Boundary conversions between the wire's pose forms and the solver's Pose (Eigen).
add_library(ik6r_pose_convert src/pose_convert.cpp src/pose_forms.cpp)
add_library(ik6r::pose_convert ALIAS ik6r_pose_convert)
target_include_directories(ik6r_pose_convert PUBLIC include)
target_link_libraries(ik6r_pose_convert PUBLIC ik6r::solver Eigen3::Eigen)
ik6r_strict_warnings(ik6r_pose_convert)

add_library(ik6r_wire
  src/json_text.cpp
  src/shape_writers.cpp
  src/parse.cpp
  src/jog.cpp
  src/replies.cpp
  src/state_message.cpp
  src/openapi.cpp)
add_library(ik6r::wire ALIAS ik6r_wire)
target_include_directories(ik6r_wire PUBLIC include)
target_link_libraries(ik6r_wire PUBLIC ik6r::motion ik6r::pose_convert ik6r::solver ik6r::arm_description
  nlohmann_json::nlohmann_json)
ik6r_strict_warnings(ik6r_wire)
