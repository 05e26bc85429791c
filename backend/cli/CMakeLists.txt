# The ik6r command-line tool: solver commands for scripts (fk, ik, batch, paper-table) and,
# through remote.cpp, calls to a running server.
add_executable(ik6r main.cpp args.cpp commands.cpp paper_table_command.cpp batch_command.cpp reachability_command.cpp npy.cpp)
target_link_libraries(ik6r PRIVATE ik6r::solver ik6r::paper ik6r::solver_threads ik6r::arm_description ik6r::urdf ik6r::wire nlohmann_json::nlohmann_json)
ik6r_strict_warnings(ik6r)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/remote.cpp)
  find_path(HTTPLIB_INCLUDE_DIR httplib.h REQUIRED)
  find_package(Threads REQUIRED)
  target_sources(ik6r PRIVATE remote.cpp)
  target_compile_definitions(ik6r PRIVATE IK6R_HAVE_REMOTE=1)
  target_include_directories(ik6r SYSTEM PRIVATE ${HTTPLIB_INCLUDE_DIR})
  target_link_libraries(ik6r PRIVATE Threads::Threads)
endif()
