# Browser page tests. web_unit: the page's pure modules under node's test runner (needs node
# only). e2e_*: playwright-core drives Debian's chromium against the real ik6r-server with the
# mock board; each exits 77 (skipped) when the server, chromium or the npm packages are missing.
find_program(IK6R_NODE NAMES node nodejs)
if(NOT IK6R_NODE)
  message(STATUS "node not found: the web unit and browser tests are not registered")
  return()
endif()

set(IK6R_WEB_DIR ${PROJECT_SOURCE_DIR}/web)
add_test(NAME web_unit COMMAND ${IK6R_NODE} --test ${IK6R_WEB_DIR}/test/)
set_tests_properties(web_unit PROPERTIES LABELS web TIMEOUT 120)

if(NOT IK6R_BUILD_WEB)
  return()
endif()

if(TARGET ik6r-server)
  set(IK6R_E2E_SERVER $<TARGET_FILE:ik6r-server>)
else()
  set(IK6R_E2E_SERVER ${CMAKE_BINARY_DIR}/backend/ik6r-server)
endif()

set(IK6R_E2E_TESTS page_loads slider_ik workspace_warning wrist_warning live_arm estop reconnect branch_lock fk_agreement jog keyboard mode_status invalid_slot ghost_labels responsive fine_control accessibility measured_warning handover handover_answers gamepad render_pacing urdf_mesh reachability_map)
foreach(t IN LISTS IK6R_E2E_TESTS)
  add_test(NAME e2e_${t} COMMAND ${IK6R_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/${t}.test.mjs)
  set_tests_properties(e2e_${t} PROPERTIES
    LABELS e2e
    TIMEOUT 240
    SKIP_RETURN_CODE 77
    # One browser at a time: chromium plus the server is heavy on a shared 2-core machine.
    RESOURCE_LOCK ik6r_browser
    ENVIRONMENT "IK6R_SERVER=${IK6R_E2E_SERVER};IK6R_BUILD_DIR=${CMAKE_BINARY_DIR};IK6R_SCREENSHOT_DIR=${CMAKE_BINARY_DIR}/e2e-screenshots")
endforeach()
