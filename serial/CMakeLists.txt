# serial/: Dynamixel Protocol 2.0 bridge (codec, transports, arm driver) and the mock board.
# The library depends on the C++ standard library, POSIX and the arm description only.
find_package(Threads REQUIRED)
# The arm port the driver implements (backend/motion/include/ik6r/motion/arm_port.hpp).
include(${PROJECT_SOURCE_DIR}/backend/motion/arm_port.cmake)

add_library(ik6r_serial
  src/crc16.cpp
  src/packet.cpp
  src/packet_parser.cpp
  src/control_table.cpp
  src/joint_mapping.cpp
  src/transport.cpp
  src/termios_speed.cpp
  src/bus.cpp
  src/arm_driver.cpp
  src/driver_link.cpp
  src/driver_cycle.cpp)
add_library(ik6r::serial ALIAS ik6r_serial)
target_include_directories(ik6r_serial PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ik6r_serial PUBLIC ik6r::arm_port ik6r::arm_description Threads::Threads)
ik6r_strict_warnings(ik6r_serial)

# The simulated bus of the mock board: control tables, motion model, fault injection. A library
# of its own so its behaviour is unit-tested without a process or a pty.
add_library(ik6r_dxl_sim src/sim_bus.cpp)
add_library(ik6r::dxl_sim ALIAS ik6r_dxl_sim)
target_link_libraries(ik6r_dxl_sim PUBLIC ik6r::serial)
ik6r_strict_warnings(ik6r_dxl_sim)

add_executable(ik6r-mockboard apps/mockboard_main.cpp apps/mockboard_server.cpp)
target_link_libraries(ik6r-mockboard PRIVATE ik6r::dxl_sim)
ik6r_strict_warnings(ik6r-mockboard)

# libFuzzer target for the packet parser: only with clang (-fsanitize=fuzzer). With another
# compiler the ctest entry in tests/serial builds it in a separate clang configure, or skips.
if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  add_executable(ik6r-fuzz-packet-parser fuzz/fuzz_packet_parser.cpp
    src/crc16.cpp src/packet.cpp src/packet_parser.cpp src/control_table.cpp src/sim_bus.cpp)
  target_include_directories(ik6r-fuzz-packet-parser PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_compile_options(ik6r-fuzz-packet-parser PRIVATE -fsanitize=fuzzer,address,undefined -g)
  target_link_options(ik6r-fuzz-packet-parser PRIVATE -fsanitize=fuzzer,address,undefined)
endif()
