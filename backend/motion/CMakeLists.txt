# backend/motion: the supervisor, the one motion clock of the arm, over the arm port (the driver
# contract serial/ implements). No Boost, no JSON: the standard library, the solver and the
# boundary pose helpers (slotOf: the singularity distances the supervisor slows down near).
add_library(ik6r_motion
  src/supervisor.cpp
  src/control.cpp
  src/step.cpp
  src/snapshot.cpp)
add_library(ik6r::motion ALIAS ik6r_motion)
target_include_directories(ik6r_motion PUBLIC include)
include(arm_port.cmake)
target_link_libraries(ik6r_motion PUBLIC ik6r::arm_port ik6r::solver ik6r::arm_description ik6r::pose_convert
  Threads::Threads)
ik6r_strict_warnings(ik6r_motion)
