# examples/: small programs to copy from. Each links only the public targets and runs under
# ctest (label `examples`), against the mock board or a server it starts, so none can rot.
# The docker and clean-clone checks are registered here too (labels `docker`, `packaging`):
# they are plain scripts with no build of their own.

set(IK6R_EXAMPLES_DIR ${CMAKE_CURRENT_SOURCE_DIR})

function(ik6r_example name)
  add_executable(example_${name} ${name}.cpp)
  set_target_properties(example_${name} PROPERTIES OUTPUT_NAME ${name})
  target_link_libraries(example_${name} PRIVATE ${ARGN})
  ik6r_strict_warnings(example_${name})
endfunction()

ik6r_example(forward_kinematics ik6r::solver)
ik6r_example(all_solutions ik6r::solver ik6r::arm_description)
ik6r_example(track_circle ik6r::solver)
if(TARGET ik6r::serial)
  ik6r_example(dxl_ping ik6r::serial)
endif()

if(NOT IK6R_BUILD_TESTS)
  return()
endif()

# The Python package's examples (examples/python/CMakeLists.txt).
if(TARGET ik6r_python)
  add_subdirectory(python)
endif()

add_test(NAME examples.forward_kinematics COMMAND example_forward_kinematics)
add_test(NAME examples.all_solutions COMMAND example_all_solutions)
add_test(NAME examples.all_solutions_kuka COMMAND example_all_solutions kuka-kr6-r700)
add_test(NAME examples.all_solutions_json COMMAND example_all_solutions ${PROJECT_SOURCE_DIR}/solver/arms/abb-irb2400.json)
add_test(NAME examples.track_circle COMMAND example_track_circle)
set_tests_properties(examples.forward_kinematics examples.all_solutions examples.all_solutions_kuka
  examples.all_solutions_json examples.track_circle PROPERTIES LABELS examples TIMEOUT 60)

# The CLI's batch mode on the pose file the README uses: three exact rows, one out of reach.
if(TARGET ik6r)
  add_test(NAME examples.cli_batch COMMAND ik6r batch --input ${IK6R_EXAMPLES_DIR}/poses.csv)
  set_tests_properties(examples.cli_batch PROPERTIES LABELS examples TIMEOUT 60
    PASS_REGULAR_EXPRESSION "status,q1,q2,q3,q4,q5,q6\nok,[-0-9.e,]+\nok,[-0-9.e,]+\nok,[-0-9.e,]+\napproximate,")
endif()

# The clean-clone check (scripts/clean-clone-check, run by CI) must find the README's two
# commands; its dry run prints them without cloning or building anything.
add_test(NAME packaging.clean_clone_plan COMMAND ${PROJECT_SOURCE_DIR}/scripts/clean-clone-check --dry-run)
set_tests_properties(packaging.clean_clone_plan PROPERTIES LABELS packaging TIMEOUT 60
  PASS_REGULAR_EXPRESSION "1\\. scripts/setup --no-run.*2\\. CTEST_ARGS='[^']*' scripts/test")
# The same for the fresh-machine check (CI runs it in place of the clean-clone check): the two
# commands exactly as the README words them.
add_test(NAME packaging.fresh_machine_plan COMMAND ${PROJECT_SOURCE_DIR}/scripts/fresh-machine-check --dry-run)
set_tests_properties(packaging.fresh_machine_plan PROPERTIES LABELS packaging TIMEOUT 60
  PASS_REGULAR_EXPRESSION "1\\. scripts/setup   \\(until.*2\\. scripts/test\n")

# Examples that need a running process: run_against.py starts it, waits for its ready line,
# runs the example and stops it (exit 77 = skipped when the process is not built).
find_program(IK6R_EXAMPLES_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT IK6R_EXAMPLES_PYTHON)
  message(STATUS "examples: /usr/bin/python3 not found; the examples against the mock board and the server are not registered")
  return()
endif()
set(IK6R_RUN_AGAINST ${IK6R_EXAMPLES_PYTHON} ${IK6R_EXAMPLES_DIR}/run_against.py)

# docker/: no engine here, so the image is checked against the README by reading both, and the
# compose file with `docker-compose config` (skipped when docker-compose is not installed).
set(IK6R_CHECK_DOCKER ${IK6R_EXAMPLES_PYTHON} ${PROJECT_SOURCE_DIR}/docker/check_docker.py)
add_test(NAME docker.dockerfile_runs_readme_setup COMMAND ${IK6R_CHECK_DOCKER} dockerfile)
add_test(NAME docker.dockerfile_check_catches_drift COMMAND ${IK6R_CHECK_DOCKER} self-test)
add_test(NAME docker.compose_config COMMAND ${IK6R_CHECK_DOCKER} compose)
set_tests_properties(docker.dockerfile_runs_readme_setup docker.dockerfile_check_catches_drift
  docker.compose_config PROPERTIES LABELS docker TIMEOUT 180 SKIP_RETURN_CODE 77)

if(TARGET example_dxl_ping AND TARGET ik6r-mockboard)
  add_test(NAME examples.dxl_ping COMMAND ${IK6R_RUN_AGAINST}
    --start "$<TARGET_FILE:ik6r-mockboard> --listen tcp://127.0.0.1:0 --quiet" --ready "tcp://[0-9.]+:[0-9]+"
    -- $<TARGET_FILE:example_dxl_ping> {})
  set_tests_properties(examples.dxl_ping PROPERTIES LABELS examples TIMEOUT 120 SKIP_RETURN_CODE 77)
endif()

# The Python clients need Debian's python3-requests and python3-websockets.
execute_process(COMMAND ${IK6R_EXAMPLES_PYTHON} -c "import requests, websockets"
                RESULT_VARIABLE IK6R_EXAMPLES_PY_MISSING OUTPUT_QUIET ERROR_QUIET)
if(TARGET ik6r-server)
  set(IK6R_EXAMPLES_SERVER $<TARGET_FILE:ik6r-server>)
else()
  set(IK6R_EXAMPLES_SERVER ${CMAKE_BINARY_DIR}/backend/ik6r-server)
endif()
if(IK6R_EXAMPLES_PY_MISSING)
  message(STATUS "examples: python3-requests or python3-websockets missing; the REST and WebSocket examples are not registered")
else()
  foreach(client rest_client ws_circle)
    add_test(NAME examples.${client} COMMAND ${IK6R_RUN_AGAINST}
      --start "${IK6R_EXAMPLES_SERVER} --serial mock --port 0" --ready "listening on (http://[0-9.]+:[0-9]+)"
      -- ${IK6R_EXAMPLES_PYTHON} ${IK6R_EXAMPLES_DIR}/${client}.py {})
    set_tests_properties(examples.${client} PROPERTIES LABELS examples TIMEOUT 120 SKIP_RETURN_CODE 77)
  endforeach()
  # The README's curl block (and its `ik6r remote` block), run as written against a real server.
  set(IK6R_README_CLI_ARGS)
  if(TARGET ik6r)
    set(IK6R_README_CLI_ARGS --cli $<TARGET_FILE:ik6r>)
  endif()
  add_test(NAME examples.readme_rest COMMAND ${IK6R_RUN_AGAINST}
    --start "${IK6R_EXAMPLES_SERVER} --serial mock --port 0" --ready "listening on (http://[0-9.]+:[0-9]+)"
    -- ${IK6R_EXAMPLES_PYTHON} ${IK6R_EXAMPLES_DIR}/check_readme_rest.py {} ${IK6R_README_CLI_ARGS})
  set_tests_properties(examples.readme_rest PROPERTIES LABELS examples TIMEOUT 120 SKIP_RETURN_CODE 77)
endif()
