# solver/: the paper's geometric IK. The core depends on the C++ standard library only, so the
# same sources cross-build for a Cortex-M7 (firmware/).
include(${CMAKE_CURRENT_SOURCE_DIR}/sources.cmake)
# Host builds batch their atan2s through SLEEF's AVX2 kernels (chosen at run time); the
# portable build, the one the firmware uses, needs nothing but libm.
if(IK6R_USE_SLEEF AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  find_library(SLEEF_LIBRARY sleef)
  find_path(SLEEF_INCLUDE_DIR sleef.h)
  if(SLEEF_LIBRARY AND SLEEF_INCLUDE_DIR)
    message(STATUS "solver: atan2 batches through SLEEF (${SLEEF_LIBRARY})")
  else()
    message(STATUS "solver: SLEEF not found, atan2 batches through libm")
  endif()
endif()
set_source_files_properties(src/atan2_batch_sleef.cpp PROPERTIES COMPILE_OPTIONS "-mavx2;-mfma")
# The batch API (ik6r/batch.hpp): the dispatcher, and on x86-64 one kernel per instruction set,
# each unit compiled for its own (chosen at run time). The firmware does not list these: there
# the header's inline loop is the batch.
set_source_files_properties(src/batch_avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2")
set_source_files_properties(src/batch_avx512.cpp PROPERTIES COMPILE_OPTIONS "-mavx512f;-mavx512dq")

# The host solver library; extra arguments are compile options for every source (the tests
# build a second copy with -march=native, tests/solver/CMakeLists.txt).
function(ik6r_add_solver_library target)
  set(dir ${CMAKE_CURRENT_FUNCTION_LIST_DIR})
  add_library(${target} ${IK6R_SOLVER_PORTABLE_SOURCES} ${dir}/src/batch.cpp)
  if(SLEEF_LIBRARY AND SLEEF_INCLUDE_DIR AND IK6R_USE_SLEEF AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
    target_sources(${target} PRIVATE ${dir}/src/atan2_batch_sleef.cpp)
    target_include_directories(${target} SYSTEM PRIVATE ${SLEEF_INCLUDE_DIR})
    target_compile_definitions(${target} PRIVATE IK6R_SOLVER_SLEEF=1)
    target_link_libraries(${target} PRIVATE ${SLEEF_LIBRARY})
  endif()
  target_compile_definitions(${target} PUBLIC IK6R_SOLVER_BATCH_DISPATCH=1)
  if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
    target_sources(${target} PRIVATE ${dir}/src/batch_avx2.cpp ${dir}/src/batch_avx512.cpp)
    target_compile_definitions(${target} PRIVATE IK6R_SOLVER_BATCH_AVX2=1 IK6R_SOLVER_BATCH_AVX512=1)
  endif()
  # A long double (x87 extended) instantiation, the reference the paper's accuracy floor solves
  # in (ik6r/paper/floor.hpp). Host only: the firmware build lists the sources itself and never
  # defines this. Only solver/src reads it, so no user of the library sees it.
  target_compile_definitions(${target} PRIVATE IK6R_SOLVER_EXTENDED=1)
  # Installed, the headers sit in <prefix>/include (cmake/Ik6rInstall.cmake exports ik6r::solver).
  target_include_directories(${target} PUBLIC $<BUILD_INTERFACE:${dir}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_compile_features(${target} PUBLIC cxx_std_17)
  # The hot path must never throw or need RTTI; -fno-math-errno lets sqrt/atan2 inline.
  target_compile_options(${target} PRIVATE -O3 -fno-exceptions -fno-rtti -fno-math-errno)
  # The same bits on every -march: no multiply-add is fused unless the source says so (with
  # -march=native g++ contracted them in the portable path and not in the SIMD one).
  target_compile_options(${target} PRIVATE -ffp-contract=off ${ARGN})
  ik6r_strict_warnings(${target})
endfunction()

ik6r_add_solver_library(ik6r_solver)
add_library(ik6r::solver ALIAS ik6r_solver)
# A second copy built with -march=native, for the tests only (tests/solver: *_native): the SIMD
# and portable paths must give the same bits there too, and the same bits as this build.
include(CheckCXXCompilerFlag)
check_cxx_compiler_flag(-march=native IK6R_HAVE_MARCH_NATIVE)
if(IK6R_BUILD_TESTS AND IK6R_HAVE_MARCH_NATIVE AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  ik6r_add_solver_library(ik6r_solver_native -march=native)
endif()

# Threads for the batch API (ik6r/batch_pool.hpp): a pool started once, and the reachability
# map on it (ik6r/reachability.hpp); host only.
find_package(Threads REQUIRED)
add_library(ik6r_solver_threads src/batch_pool.cpp src/reachability.cpp)
add_library(ik6r::solver_threads ALIAS ik6r_solver_threads)
target_link_libraries(ik6r_solver_threads PUBLIC ik6r::solver Threads::Threads)
target_compile_options(ik6r_solver_threads PRIVATE -O3)
ik6r_strict_warnings(ik6r_solver_threads)

# The paper's protocol and accuracy floor (ik6r::paper), beside the algorithm rather than in it.
add_subdirectory(paper)

# Arm description files (JSON): the configuration edge, allowed to allocate and throw.
find_package(nlohmann_json REQUIRED)
add_library(ik6r_arm_description src/arm_description.cpp)
add_library(ik6r::arm_description ALIAS ik6r_arm_description)
target_link_libraries(ik6r_arm_description PUBLIC ik6r::solver PRIVATE nlohmann_json::nlohmann_json)
target_compile_definitions(ik6r_arm_description PRIVATE IK6R_ARMS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/arms")
ik6r_strict_warnings(ik6r_arm_description)
