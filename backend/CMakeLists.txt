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

# The server library: API layer, supervisor, HTTP/WebSocket sessions (Boost.Beast 1.81: 1.74's
# body limit can be bypassed, see ../shared/reference/safety-and-robustness.md 2.1).
find_package(Boost 1.81 REQUIRED COMPONENTS program_options)
find_package(Threads REQUIRED)
add_library(ik6r_backend
  src/access.cpp
  src/api.cpp
  src/supervisor.cpp
  src/state_message.cpp
  src/rest_api.cpp
  src/ws_api.cpp
  src/openapi.cpp
  src/static_files.cpp
  src/child_process.cpp
  src/server.cpp)
add_library(ik6r::backend ALIAS ik6r_backend)
target_include_directories(ik6r_backend PUBLIC include)
target_link_libraries(ik6r_backend PUBLIC ik6r::solver ik6r::arm_description ik6r::pose_convert
  nlohmann_json::nlohmann_json Boost::headers Threads::Threads)
# The supervisor uses the driver contract's types; without the serial bridge the server runs
# with --serial none only.
if(TARGET ik6r::serial)
  target_link_libraries(ik6r_backend PUBLIC ik6r::serial)
else()
  target_include_directories(ik6r_backend PUBLIC ${PROJECT_SOURCE_DIR}/serial/include)
endif()
target_compile_definitions(ik6r_backend PRIVATE PROJECT_VERSION_STRING="${PROJECT_VERSION}"
  BOOST_BEAST_USE_STD_STRING_VIEW BOOST_ASIO_NO_DEPRECATED)
ik6r_strict_warnings(ik6r_backend)

add_executable(ik6r-server apps/server_main.cpp)
target_link_libraries(ik6r-server PRIVATE ik6r::backend Boost::program_options)
# Without --web-root the server serves <prefix>/share/ik6r/web when installed, else this tree's
# web/ (apps/server_main.cpp, defaultWebRoot).
target_compile_definitions(ik6r-server PRIVATE IK6R_SOURCE_WEB_ROOT="${PROJECT_SOURCE_DIR}/web")
if(TARGET ik6r::serial)
  target_compile_definitions(ik6r-server PRIVATE IK6R_HAVE_SERIAL=1)
  if(TARGET ik6r-mockboard)
    target_compile_definitions(ik6r-server PRIVATE IK6R_MOCKBOARD_BUILD_PATH="$<TARGET_FILE:ik6r-mockboard>")
  endif()
endif()
ik6r_strict_warnings(ik6r-server)

# Debian builds cpp-httplib as a shared library (split mode): `ik6r remote` needs it linked,
# not only its header (cli/CMakeLists.txt adds remote.cpp and the header path).
if(TARGET ik6r AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/cli/remote.cpp)
  find_library(IK6R_HTTPLIB_LIBRARY cpp-httplib)
  if(IK6R_HTTPLIB_LIBRARY)
    target_link_libraries(ik6r PRIVATE ${IK6R_HTTPLIB_LIBRARY} nlohmann_json::nlohmann_json)
  endif()
endif()
