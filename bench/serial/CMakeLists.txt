# Serial bridge speed against the real ik6r-mockboard on a pty: full cycles per second (sync
# write of 6 goals + sync read of position/velocity/current of 6) and the round-trip latency
# distribution. The bridge is built for >= 500 cycles/s and a p99 round trip <= 2 ms.
if(NOT TARGET ik6r_serial)  # IK6R_BUILD_SERIAL=OFF
  return()
endif()
add_executable(bench_serial bench_serial.cpp)
target_link_libraries(bench_serial PRIVATE ik6r::serial benchmark::benchmark)
target_include_directories(bench_serial PRIVATE ${PROJECT_SOURCE_DIR}/tests/serial)
target_compile_definitions(bench_serial PRIVATE IK6R_MOCKBOARD_PATH="$<TARGET_FILE:ik6r-mockboard>")
add_dependencies(bench_serial ik6r-mockboard)
ik6r_strict_warnings(bench_serial)
