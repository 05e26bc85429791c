# backend/: the server (ik6r-server), the REST/WS API, the supervisor, and the CLI (ik6r).
# The folders follow the data path (docs/architecture.md):
#   server/  the sessions (bytes only), RestApi and WsApi, access rules, static files  ik6r::backend
#   wire/    the JSON codec: parsers, writers, the state message, OpenAPI             ik6r::wire
#            and the pose forms at the boundary (no JSON)                              ik6r::pose_convert
#   motion/  the supervisor over the arm port: no Boost, no JSON                       ik6r::motion
# One C++ namespace for all three, ik6r::server; the include paths follow the folders
# (ik6r/server/, ik6r/wire/, ik6r/motion/).
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(nlohmann_json REQUIRED)
find_package(Threads REQUIRED)
# Boost.Beast 1.81: 1.74's body limit can be bypassed (docs/safety.md section 2, "Which Boost").
find_package(Boost 1.81 REQUIRED COMPONENTS program_options)

add_subdirectory(wire)
add_subdirectory(motion)
add_subdirectory(cli)
add_subdirectory(server)

add_executable(ik6r-server apps/server_main.cpp)
target_link_libraries(ik6r-server PRIVATE ik6r::backend Boost::program_options)
# Without --web-root the server serves <prefix>/share/ik6r/web when installed, else this tree's
# web/ (apps/server_main.cpp, defaultWebRoot).
target_compile_definitions(ik6r-server PRIVATE IK6R_SOURCE_WEB_ROOT="${PROJECT_SOURCE_DIR}/web")
if(TARGET ik6r::serial)
  target_link_libraries(ik6r-server PRIVATE ik6r::serial)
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
