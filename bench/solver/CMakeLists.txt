# Solver speed: ns per pose for all 8 solutions and for nearest, float and double, beside
# KDL's numerical solvers on the same poses in the same run (bench/README.md).
find_package(orocos_kdl QUIET)
add_executable(bench_solver bench_solver.cpp branch_floor.cpp bench_batch.cpp)
target_link_libraries(bench_solver PRIVATE ik6r::solver ik6r::paper ik6r::solver_threads benchmark::benchmark)
# The floor row restates the solver's arithmetic: it gets the solver's flags too (inline sqrt).
set_source_files_properties(branch_floor.cpp PROPERTIES COMPILE_OPTIONS "-fno-math-errno")
if(orocos_kdl_FOUND)
  target_compile_definitions(bench_solver PRIVATE IK6R_HAVE_KDL=1)
  target_include_directories(bench_solver SYSTEM PRIVATE ${orocos_kdl_INCLUDE_DIRS})
  target_link_libraries(bench_solver PRIVATE ${orocos_kdl_LIBRARIES})
else()
  message(STATUS "bench_solver: KDL not found, the KDL comparison is left out")
endif()
# Instructions per pose (valgrind --tool=callgrind; bench/solver/instructions.sh runs it).
add_executable(bench_solver_count count_instructions.cpp)
target_link_libraries(bench_solver_count PRIVATE ik6r::solver ik6r::paper)
