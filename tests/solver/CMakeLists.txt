# One test file per solver header; each includes its header first.
set(IK6R_SOLVER_TESTS test_math test_pose test_arm test_status test_forward test_inverse test_inverse_lanes test_arm_description
    test_jacobian test_paper_protocol test_paper_floor test_no_allocation test_batch test_sp_fpu)
foreach(t ${IK6R_SOLVER_TESTS})
  add_executable(${t} ${t}.cpp)
  target_link_libraries(${t} PRIVATE ik6r::solver ik6r::paper ik6r::arm_description GTest::gtest GTest::gtest_main)
  target_include_directories(${t} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  ik6r_strict_warnings(${t})
  gtest_discover_tests(${t} PROPERTIES LABELS solver TIMEOUT 300 DISCOVERY_TIMEOUT 60)
endforeach()
target_compile_definitions(test_arm_description PRIVATE IK6R_ARMS_DIR="${PROJECT_SOURCE_DIR}/solver/arms")
# The batch API's thread pool (ik6r::solver_threads).
add_executable(test_batch_pool test_batch_pool.cpp)
target_link_libraries(test_batch_pool PRIVATE ik6r::solver_threads ik6r::paper GTest::gtest GTest::gtest_main)
target_include_directories(test_batch_pool PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
ik6r_strict_warnings(test_batch_pool)
gtest_discover_tests(test_batch_pool PROPERTIES LABELS solver TIMEOUT 300 DISCOVERY_TIMEOUT 60)
# Same bits on every -march: the solver's digest as shipped and as built with -march=native
# (ik6r_solver_native, solver/CMakeLists.txt), and the lanes and batch tests against the native
# copy (the SIMD and portable paths compiled with every instruction this machine has).
add_executable(solver_digest solver_digest.cpp)
target_link_libraries(solver_digest PRIVATE ik6r::solver ik6r::paper)
target_include_directories(solver_digest PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
ik6r_strict_warnings(solver_digest)
if(TARGET ik6r_solver_native)
  add_executable(solver_digest_native solver_digest.cpp)
  # The native copies take the paper's headers (the tests' random joints) without ik6r::paper,
  # which would link the shipped solver beside the native one.
  set(paper_headers $<TARGET_PROPERTY:ik6r_paper,INTERFACE_INCLUDE_DIRECTORIES>)
  target_link_libraries(solver_digest_native PRIVATE ik6r_solver_native)
  target_include_directories(solver_digest_native PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${paper_headers})
  target_compile_options(solver_digest_native PRIVATE -march=native -ffp-contract=off)
  ik6r_strict_warnings(solver_digest_native)
  add_test(NAME solver.native_same_bits
           COMMAND ${CMAKE_COMMAND} -DBASELINE=$<TARGET_FILE:solver_digest> -DNATIVE=$<TARGET_FILE:solver_digest_native>
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/compare_digests.cmake)
  set_tests_properties(solver.native_same_bits PROPERTIES LABELS solver TIMEOUT 300)
  foreach(t test_inverse_lanes test_batch)
    add_executable(${t}_native ${t}.cpp)
    target_link_libraries(${t}_native PRIVATE ik6r_solver_native GTest::gtest GTest::gtest_main)
    target_include_directories(${t}_native PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${paper_headers})
    target_compile_options(${t}_native PRIVATE -march=native -ffp-contract=off)
    ik6r_strict_warnings(${t}_native)
    gtest_discover_tests(${t}_native TEST_PREFIX native. PROPERTIES LABELS solver TIMEOUT 300 DISCOVERY_TIMEOUT 60)
  endforeach()
endif()
# The reachability map (ik6r::solver_threads).
add_executable(test_reachability test_reachability.cpp)
target_link_libraries(test_reachability PRIVATE ik6r::solver_threads ik6r::paper GTest::gtest GTest::gtest_main)
target_include_directories(test_reachability PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
ik6r_strict_warnings(test_reachability)
gtest_discover_tests(test_reachability PROPERTIES LABELS solver TIMEOUT 300 DISCOVERY_TIMEOUT 60)
# The README's C++ block (section "The solver from C++"), extracted at build time and compiled
# against ik6r::solver by the test itself: a block that is missing or does not compile fails
# solver.readme_cpp, not the whole build.
set(IK6R_README_CPP ${CMAKE_CURRENT_BINARY_DIR}/readme_cpp.cpp)
add_custom_command(OUTPUT ${IK6R_README_CPP}
  COMMAND ${CMAKE_COMMAND} -DMODE=extract -DREADME=${PROJECT_SOURCE_DIR}/README.md -DOUT=${IK6R_README_CPP}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/readme_cpp.cmake
  DEPENDS ${PROJECT_SOURCE_DIR}/README.md ${CMAKE_CURRENT_SOURCE_DIR}/readme_cpp.cmake
  COMMENT "the README's C++ block")
add_executable(readme_cpp EXCLUDE_FROM_ALL ${IK6R_README_CPP})
target_link_libraries(readme_cpp PRIVATE ik6r::solver)
ik6r_strict_warnings(readme_cpp)
add_test(NAME solver.readme_cpp
         COMMAND ${CMAKE_COMMAND} -DMODE=run -DBUILD_DIR=${PROJECT_BINARY_DIR} -DTARGET=readme_cpp
                 -DEXE=$<TARGET_FILE:readme_cpp> -P ${CMAKE_CURRENT_SOURCE_DIR}/readme_cpp.cmake)
set_tests_properties(solver.readme_cpp PROPERTIES LABELS solver TIMEOUT 300)
