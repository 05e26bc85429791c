# `cmake --install BUILD --prefix P`: the programs (server, CLI, mock board), the page with
# three.js only, the arm files, the solver's headers and library, and a CMake package config,
# so that another project's find_package(ik6r) gives ik6r::solver (tests/install builds one of
# the examples that way: ctest packaging.install_consume). The paper's protocol (ik6r::paper,
# solver/paper/) is how this repository measures the solver, not part of it, and stays out.
include(CMakePackageConfigHelpers)
set(IK6R_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/ik6r)

install(TARGETS ik6r_solver EXPORT ik6rTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
set_target_properties(ik6r_solver PROPERTIES EXPORT_NAME solver)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/solver/include/ik6r DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT ik6rTargets NAMESPACE ik6r:: DESTINATION ${IK6R_INSTALL_CMAKEDIR})
configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/ik6rConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/ik6rConfig.cmake INSTALL_DESTINATION ${IK6R_INSTALL_CMAKEDIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/ik6rConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/ik6rConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/ik6rConfigVersion.cmake
  DESTINATION ${IK6R_INSTALL_CMAKEDIR})

foreach(program ik6r-server ik6r ik6r-mockboard)
  if(TARGET ${program})
    install(TARGETS ${program} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  endif()
endforeach()

# The page: what the server serves (backend/apps/server_main.cpp finds <prefix>/share/ik6r/web
# from <prefix>/bin), three.js from npm but none of the browser tests' packages.
set(IK6R_INSTALL_DATADIR ${CMAKE_INSTALL_DATADIR}/ik6r)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/web/ DESTINATION ${IK6R_INSTALL_DATADIR}/web
  PATTERN node_modules EXCLUDE PATTERN test EXCLUDE PATTERN package-lock.json EXCLUDE)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/web/node_modules/three DESTINATION ${IK6R_INSTALL_DATADIR}/web/node_modules
  OPTIONAL)
install(CODE "
  if(NOT EXISTS \"\$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/${IK6R_INSTALL_DATADIR}/web/node_modules/three/build/three.module.js\")
    message(FATAL_ERROR \"three.js is missing from web/node_modules (run scripts/setup, or npm ci in web/)\")
  endif()")
install(DIRECTORY ${PROJECT_SOURCE_DIR}/solver/arms DESTINATION ${IK6R_INSTALL_DATADIR})

# The install and a consumer of it, from ctest (label packaging): tests/install/run.cmake
# installs this build into a folder of the build tree and builds tests/install against it.
if(IK6R_BUILD_TESTS)
  add_test(NAME packaging.install_consume
    COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${CMAKE_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
            -DWORK_DIR=${CMAKE_BINARY_DIR}/install-test -P ${PROJECT_SOURCE_DIR}/tests/install/run.cmake)
  set_tests_properties(packaging.install_consume PROPERTIES LABELS packaging TIMEOUT 300)
endif()
