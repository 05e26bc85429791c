# The Cortex-M7 firmware, configured with cmake/arm-none-eabi.cmake as its own CMake project
# (the parent build uses the host compiler; firmware/CMakeLists.txt drives this one).
cmake_minimum_required(VERSION 3.22)
project(ik6r-firmware LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
# -O2, the optimisation the figures are quoted for (CMake's Release default is -O3).
set(CMAKE_C_FLAGS_RELEASE "-O2 -DNDEBUG")
set(CMAKE_CXX_FLAGS_RELEASE "-O2 -DNDEBUG")
if(NOT IK6R_SOURCE_DIR)
  message(FATAL_ERROR "IK6R_SOURCE_DIR must name the repository root")
endif()
set(IK6R_FIRMWARE_SAMPLES 100 CACHE STRING "Samples when the command line gives none")
set(IK6R_FIRMWARE_SEED 1 CACHE STRING "Seed when the command line gives none")
option(IK6R_WERROR "Treat warnings as errors" OFF)

function(ik6r_firmware_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wconversion -Wshadow)
  if(IK6R_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

# The portable solver, compiled as it is for the host (arm_description.cpp is the
# configuration edge: JSON, strings, exceptions; it has no place on the target).
# The same sources as the host's ik6r::solver (solver/CMakeLists.txt); the options and
# definitions below are the target's own (code size, the FPU), none of them changes an equation.
include(${IK6R_SOURCE_DIR}/solver/sources.cmake)
add_library(ik6r_solver_m7 STATIC ${IK6R_SOLVER_PORTABLE_SOURCES})
target_include_directories(ik6r_solver_m7 PUBLIC ${IK6R_SOURCE_DIR}/solver/include)
target_compile_options(ik6r_solver_m7 PRIVATE -fno-math-errno -fstack-usage)
# Target only: no block reordering. GCC's reordering copies blocks to lay out the likely path,
# which here costs more code than it saves instructions (measured, explicit-2: float solver text
# 9,378 -> 9,290 B, nearest 1,944 -> 1,926 instructions, inverse 4,741 -> 4,788).
target_compile_options(ik6r_solver_m7 PRIVATE -fno-reorder-blocks)
# The float atan2 of the batches: a polynomial on the FPU (solver/src/atan2f_poly.hpp) instead of
# the C library's atan2f (about 35 instructions a call instead of 100).
target_compile_definitions(ik6r_solver_m7 PRIVATE IK6R_SOLVER_ATAN2F_POLY=1)
# Code size where the default variant does not go (solver/src/inverse_common.hpp): the implicit
# variants' products out of line and compiled for size, short loops of calls kept as loops.
target_compile_definitions(ik6r_solver_m7 PRIVATE IK6R_SOLVER_COMPACT=1)
ik6r_firmware_warnings(ik6r_solver_m7)
# The paper's protocol (ik6r::paper on the host, solver/paper/): header only, over the solver.
add_library(ik6r_paper_m7 INTERFACE)
target_include_directories(ik6r_paper_m7 INTERFACE ${IK6R_SOURCE_DIR}/solver/paper/include)
target_link_libraries(ik6r_paper_m7 INTERFACE ik6r_solver_m7)

# Start-up, semihosting and the board's cost clock, shared by both images.
add_library(ik6r_board_m7 STATIC startup.cpp semihosting.cpp instruction_clock.cpp stack_probe.cpp)
target_include_directories(ik6r_board_m7 PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
ik6r_firmware_warnings(ik6r_board_m7)

function(ik6r_firmware_image name)
  add_executable(${name} ${ARGN})
  set_target_properties(${name} PROPERTIES SUFFIX ".elf" LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/mps2_an500.ld)
  # The board library last but whole: startup.cpp's vector table is referenced by no one.
  target_link_libraries(${name} PRIVATE ik6r_paper_m7 ik6r_solver_m7 -Wl,--whole-archive ik6r_board_m7 -Wl,--no-whole-archive)
  target_link_options(${name} PRIVATE
    -T${CMAKE_CURRENT_SOURCE_DIR}/mps2_an500.ld -Wl,-Map=${CMAKE_CURRENT_BINARY_DIR}/${name}.map)
  ik6r_firmware_warnings(${name})
  add_custom_command(TARGET ${name} POST_BUILD COMMAND ${CMAKE_SIZE} $<TARGET_FILE:${name}> VERBATIM)
endfunction()

# The firmware: the paper's protocol, its cost and stack on target.
ik6r_firmware_image(ik6r-firmware main.cpp)
# solver/src for soft_double.hpp: the firmware prints what its kernels cost alone.
target_include_directories(ik6r-firmware PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../protocol ${IK6R_SOURCE_DIR}/solver/src)
target_compile_definitions(ik6r-firmware PRIVATE
  IK6R_FIRMWARE_SAMPLES=${IK6R_FIRMWARE_SAMPLES} IK6R_FIRMWARE_SEED=${IK6R_FIRMWARE_SEED})
add_custom_command(TARGET ik6r-firmware POST_BUILD COMMAND ${CMAKE_SIZE} -t $<TARGET_FILE:ik6r_solver_m7> VERBATIM)

# Only for their maps and profiles: what the solver in one scalar adds to an application.
foreach(scalar float double)
  ik6r_firmware_image(ik6r-solver-${scalar} solver_probe.cpp)
  target_compile_definitions(ik6r-solver-${scalar} PRIVATE IK6R_PROBE_SCALAR=${scalar})
endforeach()
ik6r_firmware_image(ik6r-solver-dblsp solver_probe.cpp)
target_compile_definitions(ik6r-solver-dblsp PRIVATE IK6R_PROBE_SCALAR=double IK6R_PROBE_SP_FPU=1)
