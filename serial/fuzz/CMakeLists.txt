# Stand-alone clang build of the parser fuzzer, used by the ctest entry when the main build is
# not clang: cmake -S serial/fuzz -B <dir> -DCMAKE_CXX_COMPILER=clang++
cmake_minimum_required(VERSION 3.22)
project(ik6r_serial_fuzz LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(serial ${CMAKE_CURRENT_SOURCE_DIR}/..)
add_executable(ik6r-fuzz-packet-parser fuzz_packet_parser.cpp
  ${serial}/src/crc16.cpp ${serial}/src/packet.cpp ${serial}/src/packet_parser.cpp
  ${serial}/src/control_table.cpp ${serial}/src/sim_bus.cpp)
target_include_directories(ik6r-fuzz-packet-parser PRIVATE ${serial}/include)
target_compile_options(ik6r-fuzz-packet-parser PRIVATE -O1 -g -fsanitize=fuzzer,address,undefined)
target_link_options(ik6r-fuzz-packet-parser PRIVATE -fsanitize=fuzzer,address,undefined)
