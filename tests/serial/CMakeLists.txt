# tests/serial/: one test file per serial/ header; the driver, bus and mock board tests run
# the real ik6r-mockboard process over a real pty (or TCP on an ephemeral port).
if(NOT TARGET ik6r_serial)  # IK6R_BUILD_SERIAL=OFF
  return()
endif()
set(ik6r_serial_tests
  crc16 packet packet_parser control_table joint_mapping transport bus sim_bus mockboard arm_driver)
foreach(name ${ik6r_serial_tests})
  add_executable(test_serial_${name} test_${name}.cpp)
  target_link_libraries(test_serial_${name} PRIVATE ik6r::dxl_sim GTest::gtest_main)
  target_compile_definitions(test_serial_${name} PRIVATE IK6R_MOCKBOARD_PATH="$<TARGET_FILE:ik6r-mockboard>")
  add_dependencies(test_serial_${name} ik6r-mockboard)
  ik6r_strict_warnings(test_serial_${name})
  gtest_discover_tests(test_serial_${name}
    TEST_PREFIX "serial.${name}."
    DISCOVERY_TIMEOUT 60
    PROPERTIES LABELS serial TIMEOUT 120)
endforeach()

# A short libFuzzer run of the packet parser. With clang as the main compiler the fuzzer is a
# target of this build; otherwise the script builds it in a separate clang configure, and the
# test is skipped (return code 77) when clang or libFuzzer is not installed.
set(ik6r_prebuilt_fuzzer "")
if(TARGET ik6r-fuzz-packet-parser)
  set(ik6r_prebuilt_fuzzer $<TARGET_FILE:ik6r-fuzz-packet-parser>)
endif()
add_test(NAME serial.fuzz_packet_parser
  COMMAND ${PROJECT_SOURCE_DIR}/tests/run_fuzz.sh ${PROJECT_SOURCE_DIR}/serial/fuzz
          ${CMAKE_CURRENT_BINARY_DIR}/fuzz-build 15 ik6r-fuzz-packet-parser ${ik6r_prebuilt_fuzzer})
# RUN_SERIAL, as the API fuzzer: its build takes both cores.
set_tests_properties(serial.fuzz_packet_parser PROPERTIES LABELS "serial;fuzz" TIMEOUT 300 SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)
