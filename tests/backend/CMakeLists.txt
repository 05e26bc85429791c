# Backend tests: GoogleTest units for the API layer, the supervisor and static files, and
# integration tests that run the real ik6r-server (with the real mock board on a pty where the
# serial bridge is built) against real HTTP and WebSocket clients.
set(IK6R_BACKEND_UNIT_TESTS test_api test_supervisor test_static_files test_rest_api test_ws_api test_access
  test_state_message test_shape_writers test_openapi test_pose_forms)
foreach(t ${IK6R_BACKEND_UNIT_TESTS})
  add_executable(${t} ${t}.cpp)
  target_link_libraries(${t} PRIVATE ik6r::backend GTest::gtest GTest::gtest_main)
  target_include_directories(${t} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  ik6r_strict_warnings(${t})
  gtest_discover_tests(${t} PROPERTIES LABELS backend TIMEOUT 120 DISCOVERY_TIMEOUT 60)
endforeach()
# The paper's seeded joints (ik6r::paper) for the supervisor's random moves.
target_link_libraries(test_supervisor PRIVATE ik6r::paper)

# The motion path: a supervisor step and a bus cycle allocate nothing (a counting operator new;
# the driver against the mock board's SimBus in process, one cycle at a time).
add_executable(test_motion_no_allocation test_motion_no_allocation.cpp)
target_link_libraries(test_motion_no_allocation PRIVATE ik6r::motion ik6r::dxl_sim GTest::gtest GTest::gtest_main)
ik6r_strict_warnings(test_motion_no_allocation)
gtest_discover_tests(test_motion_no_allocation PROPERTIES LABELS backend TIMEOUT 120 DISCOVERY_TIMEOUT 60)

# The C++ HTTP client test: REST answers equal the solver's (cpp-httplib as a client only).
# Debian builds cpp-httplib as a shared library (split mode): link it as well as the header.
find_path(IK6R_HTTPLIB_INCLUDE_DIR httplib.h)
find_library(IK6R_HTTPLIB_LIBRARY cpp-httplib)
if(IK6R_HTTPLIB_INCLUDE_DIR AND IK6R_HTTPLIB_LIBRARY)
  add_executable(test_server_rest test_server_rest.cpp)
  target_link_libraries(test_server_rest PRIVATE ik6r::backend GTest::gtest GTest::gtest_main ${IK6R_HTTPLIB_LIBRARY})
  target_include_directories(test_server_rest SYSTEM PRIVATE ${IK6R_HTTPLIB_INCLUDE_DIR})
  target_compile_definitions(test_server_rest PRIVATE IK6R_SERVER_PATH="$<TARGET_FILE:ik6r-server>")
  add_dependencies(test_server_rest ik6r-server)
  ik6r_strict_warnings(test_server_rest)
  add_test(NAME backend.server_rest COMMAND test_server_rest)
  set_tests_properties(backend.server_rest PROPERTIES LABELS backend TIMEOUT 180)
endif()

# A short libFuzzer run (ASan + UBSan) of what clients send as text: the REST routes over a fake
# driver, the WebSocket message parsers and the arm-description loader (backend/fuzz). Built in
# its own clang configure; skipped (77) without clang or libFuzzer.
add_test(NAME backend.fuzz_api
  COMMAND ${PROJECT_SOURCE_DIR}/tests/run_fuzz.sh ${PROJECT_SOURCE_DIR}/backend/fuzz
          ${CMAKE_CURRENT_BINARY_DIR}/fuzz-build 20 ik6r-fuzz-api)
# RUN_SERIAL: its clang build and the sanitised run take both cores, which would starve the
# timing-sensitive browser and supervision tests beside it.
set_tests_properties(backend.fuzz_api PROPERTIES LABELS "backend;fuzz" TIMEOUT 400 SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)

# Python integration tests need Debian's python3 (requests, websockets); the pyenv python on
# developer machines does not see those modules.
find_program(IK6R_SYSTEM_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(IK6R_SYSTEM_PYTHON)
  execute_process(COMMAND ${IK6R_SYSTEM_PYTHON} -c "import requests, websockets"
                  RESULT_VARIABLE IK6R_PY_MODULES_MISSING OUTPUT_QUIET ERROR_QUIET)
endif()
if(IK6R_SYSTEM_PYTHON AND NOT IK6R_PY_MODULES_MISSING)
  set(IK6R_PY_ENV "IK6R_SERVER=$<TARGET_FILE:ik6r-server>" "IK6R_WEB_ROOT=${PROJECT_SOURCE_DIR}/web")
  if(TARGET ik6r-mockboard)
    list(APPEND IK6R_PY_ENV "IK6R_MOCKBOARD=$<TARGET_FILE:ik6r-mockboard>")
  endif()
  set(IK6R_PY_TESTS rest_api http_limits websocket openapi memory ws_protocol)
  if(TARGET ik6r AND EXISTS ${PROJECT_SOURCE_DIR}/backend/cli/remote.cpp)
    list(APPEND IK6R_PY_ENV "IK6R_CLI=$<TARGET_FILE:ik6r>")
    list(APPEND IK6R_PY_TESTS remote_cli)
  endif()
  if(TARGET ik6r-mockboard)
    list(APPEND IK6R_PY_TESTS supervised_motion jog stalled_client)
  endif()
  foreach(t ${IK6R_PY_TESTS})
    add_test(NAME backend.${t} COMMAND ${IK6R_SYSTEM_PYTHON} -m unittest -v test_${t}
             WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/integration)
    set_tests_properties(backend.${t} PROPERTIES LABELS backend TIMEOUT 240 ENVIRONMENT "${IK6R_PY_ENV}")
  endforeach()
else()
  message(STATUS "backend: /usr/bin/python3 with requests and websockets not found; Python integration tests skipped")
endif()
