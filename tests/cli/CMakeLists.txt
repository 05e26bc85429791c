# The CLI as a user runs it (a real process, its stdout, stderr and exit codes), and the
# boundary pose conversions it shares with the server.
add_executable(test_pose_convert test_pose_convert.cpp)
target_link_libraries(test_pose_convert PRIVATE ik6r::pose_convert ik6r::paper GTest::gtest GTest::gtest_main)
ik6r_strict_warnings(test_pose_convert)
gtest_discover_tests(test_pose_convert PROPERTIES LABELS cli TIMEOUT 120 DISCOVERY_TIMEOUT 60)

find_package(Python3 COMPONENTS Interpreter)
if(Python3_FOUND)
  add_test(NAME cli.commands COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_cli.py $<TARGET_FILE:ik6r>)
  set_tests_properties(cli.commands PROPERTIES LABELS cli TIMEOUT 300)
endif()
