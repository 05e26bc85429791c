# Stand-alone clang build of the API fuzzer (the main build is GCC): the solver, the arm loader
# and the backend's socket-free API layer, with libFuzzer, ASan and UBSan.
#   cmake -S backend/fuzz -B <dir> -DCMAKE_CXX_COMPILER=clang++ && cmake --build <dir>
cmake_minimum_required(VERSION 3.22)
project(ik6r_api_fuzz LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(nlohmann_json REQUIRED)
find_package(urdfdom REQUIRED)  # RestApi serves the arm as a URDF (urdf/)
get_filename_component(root ${CMAKE_CURRENT_SOURCE_DIR}/../.. ABSOLUTE)
include(${root}/solver/sources.cmake)
add_executable(ik6r-fuzz-api fuzz_api.cpp ${IK6R_SOLVER_PORTABLE_SOURCES}
  ${root}/solver/src/arm_description.cpp
  ${root}/urdf/src/urdf_import.cpp ${root}/urdf/src/urdf_export.cpp ${root}/urdf/src/arm_source.cpp
  ${root}/urdf/src/mesh_urls.cpp
  ${root}/backend/server/src/access.cpp ${root}/backend/server/src/rest_api.cpp ${root}/backend/server/src/ws_api.cpp
  ${root}/backend/wire/src/json_text.cpp ${root}/backend/wire/src/shape_writers.cpp ${root}/backend/wire/src/parse.cpp ${root}/backend/wire/src/jog.cpp
  ${root}/backend/wire/src/replies.cpp ${root}/backend/wire/src/openapi.cpp ${root}/backend/wire/src/state_message.cpp
  ${root}/backend/wire/src/pose_convert.cpp ${root}/backend/wire/src/pose_forms.cpp
  ${root}/backend/motion/src/supervisor.cpp ${root}/backend/motion/src/control.cpp ${root}/backend/motion/src/step.cpp
  ${root}/backend/motion/src/snapshot.cpp)
target_include_directories(ik6r-fuzz-api PRIVATE ${root}/solver/include ${root}/urdf/include ${root}/urdf/src
  ${root}/backend/server/include ${root}/backend/wire/include ${root}/backend/motion/include
  ${root}/serial/include ${root}/tests/backend)
target_compile_definitions(ik6r-fuzz-api PRIVATE IK6R_ARMS_DIR="${root}/solver/arms" PROJECT_VERSION_STRING="fuzz")
target_link_libraries(ik6r-fuzz-api PRIVATE Eigen3::Eigen nlohmann_json::nlohmann_json urdfdom::urdfdom_model)
target_compile_options(ik6r-fuzz-api PRIVATE -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined)
target_link_options(ik6r-fuzz-api PRIVATE -fsanitize=fuzzer,address,undefined)
