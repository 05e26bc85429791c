# One test file per solver header (DESIGN.md section 8); each includes its header first.
set(IK6R_SOLVER_TESTS test_math test_pose test_arm test_status test_forward test_inverse test_inverse_lanes test_arm_description
    test_paper_protocol test_no_allocation test_batch)
foreach(t ${IK6R_SOLVER_TESTS})
  add_executable(${t} ${t}.cpp)
  target_link_libraries(${t} PRIVATE ik6r::solver ik6r::arm_description GTest::gtest GTest::gtest_main)
  target_include_directories(${t} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  ik6r_strict_warnings(${t})
  gtest_discover_tests(${t} PROPERTIES LABELS solver TIMEOUT 300 DISCOVERY_TIMEOUT 60)
endforeach()
target_compile_definitions(test_arm_description PRIVATE IK6R_ARMS_DIR="${PROJECT_SOURCE_DIR}/solver/arms")
# The batch API's thread pool (ik6r::solver_threads).
add_executable(test_batch_pool test_batch_pool.cpp)
target_link_libraries(test_batch_pool PRIVATE ik6r::solver_threads GTest::gtest GTest::gtest_main)
target_include_directories(test_batch_pool PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
ik6r_strict_warnings(test_batch_pool)
gtest_discover_tests(test_batch_pool PROPERTIES LABELS solver TIMEOUT 300 DISCOVERY_TIMEOUT 60)
