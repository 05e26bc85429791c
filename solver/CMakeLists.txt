# solver/: the paper's geometric IK. The core depends on the C++ standard library only, so the
# same sources cross-build for a Cortex-M7 (firmware/).
add_library(ik6r_solver src/forward.cpp src/inverse.cpp)
add_library(ik6r::solver ALIAS ik6r_solver)
target_include_directories(ik6r_solver PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(ik6r_solver PUBLIC cxx_std_17)
# The hot path must never throw or need RTTI; -fno-math-errno lets sqrt/atan2 inline.
target_compile_options(ik6r_solver PRIVATE -fno-exceptions -fno-rtti -fno-math-errno)
ik6r_strict_warnings(ik6r_solver)

# Arm description files (JSON): the configuration edge, allowed to allocate and throw.
find_package(nlohmann_json REQUIRED)
add_library(ik6r_arm_description src/arm_description.cpp)
add_library(ik6r::arm_description ALIAS ik6r_arm_description)
target_link_libraries(ik6r_arm_description PUBLIC ik6r::solver PRIVATE nlohmann_json::nlohmann_json)
target_compile_definitions(ik6r_arm_description PRIVATE IK6R_ARMS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/arms")
ik6r_strict_warnings(ik6r_arm_description)
