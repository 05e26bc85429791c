# ik6r::arm_port: the driver contract (include/ik6r/motion/arm_port.hpp), header only and
# standard library only. Included by backend/motion (the supervisor uses it) and by serial/
# (which implements it, and builds without the backend).
include_guard(GLOBAL)
add_library(ik6r_arm_port INTERFACE)
add_library(ik6r::arm_port ALIAS ik6r_arm_port)
target_include_directories(ik6r_arm_port INTERFACE ${CMAKE_CURRENT_LIST_DIR}/include)
