# backend/server: the HTTP/WebSocket sessions (they only move bytes), RestApi and WsApi (pure
# functions of session state, request and time), the access rules, static files, and the mock
# board launcher. Boost.Beast (found in ../CMakeLists.txt) only here.
add_library(ik6r_backend
  src/access.cpp
  src/rest_api.cpp
  src/ws_api.cpp
  src/static_files.cpp
  src/child_process.cpp
  src/shared.cpp
  src/ws_session.cpp
  src/http_session.cpp
  src/reachability_cache.cpp
  src/server.cpp)
add_library(ik6r::backend ALIAS ik6r_backend)
add_library(ik6r::server ALIAS ik6r_backend)
target_include_directories(ik6r_backend PUBLIC include)
target_link_libraries(ik6r_backend PUBLIC ik6r::wire ik6r::motion ik6r::solver ik6r::arm_description ik6r::urdf ik6r::solver_threads
  nlohmann_json::nlohmann_json Boost::headers Threads::Threads)
target_compile_definitions(ik6r_backend PRIVATE PROJECT_VERSION_STRING="${PROJECT_VERSION}"
  BOOST_BEAST_USE_STD_STRING_VIEW BOOST_ASIO_NO_DEPRECATED)
ik6r_strict_warnings(ik6r_backend)
