# The compose demo, live: a dockerd of its own, the image built through the compose file, the
# two containers up, the page, REST and WebSocket checked from this machine
# (compose_live.sh). It takes minutes and starts a daemon as root, so it is registered only
# with -DIK6R_DOCKER_LIVE=ON (.ci/run turns it on); then it is skipped (exit 77) only where
# dockerd cannot start.
option(IK6R_DOCKER_LIVE "Register the live docker compose test (builds the image, needs root and docker.io)" OFF)
if(NOT IK6R_DOCKER_LIVE)
  return()
endif()
add_test(NAME docker.live_compose
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/compose_live.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/docker-live)
set_tests_properties(docker.live_compose PROPERTIES
  LABELS docker-live
  TIMEOUT 2400
  SKIP_RETURN_CODE 77
  # chromium, and the demo's fixed port 127.0.0.1:8080.
  RESOURCE_LOCK "ik6r_browser;ik6r_port_8080"
  # The image build takes both cores for minutes: alone, so timing-sensitive tests do not run
  # starved beside it.
  RUN_SERIAL TRUE)
