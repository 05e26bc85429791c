# ctest packaging.install_consume: `cmake --install` this build into WORK_DIR/prefix, check
# what a user gets there, then configure, build and run tests/install against that prefix.
#   cmake -DBUILD_DIR=... -DSOURCE_DIR=... -DWORK_DIR=... -P tests/install/run.cmake
file(REMOVE_RECURSE ${WORK_DIR})
set(prefix ${WORK_DIR}/prefix)
function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE out)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "failed (${rc}): ${ARGN}\n${out}")
  endif()
  set(last_output "${out}" PARENT_SCOPE)
endfunction()

run(${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix})
foreach(f bin/ik6r-server bin/ik6r bin/ik6r-mockboard include/ik6r/inverse.hpp include/ik6r/forward.hpp
          share/ik6r/web/index.html share/ik6r/web/node_modules/three/build/three.module.js
          share/ik6r/arms/paper.json lib/cmake/ik6r/ik6rConfig.cmake)
  if(NOT EXISTS ${prefix}/${f})
    message(FATAL_ERROR "not installed: ${prefix}/${f}")
  endif()
endforeach()
# The solver as installed is the algorithm only: the paper's protocol (ik6r::paper) stays in
# the source tree, and nothing of its long double build reaches a user's compile line.
foreach(f include/ik6r/paper include/ik6r/paper_protocol.hpp)
  if(EXISTS ${prefix}/${f})
    message(FATAL_ERROR "installed, but not part of the solver: ${prefix}/${f}")
  endif()
endforeach()
function(refuse_lines glob regex why)
  file(GLOB_RECURSE files ${glob})
  foreach(f ${files})
    file(STRINGS ${f} hits REGEX "${regex}")
    if(hits)
      message(FATAL_ERROR "${why}: ${f}")
    endif()
  endforeach()
endfunction()
refuse_lines(${prefix}/include/ik6r/*.hpp "#include \"ik6r/paper" "an installed solver header includes the paper's protocol")
refuse_lines(${prefix}/lib/cmake/ik6r/*.cmake "IK6R_SOLVER_EXTENDED" "the installed package passes the solver's long double define on")
file(GLOB extra LIST_DIRECTORIES true ${prefix}/share/ik6r/web/node_modules/*)
if(NOT extra STREQUAL "${prefix}/share/ik6r/web/node_modules/three")
  message(FATAL_ERROR "the installed page holds more than three.js: ${extra}")
endif()

run(${CMAKE_COMMAND} -S ${SOURCE_DIR}/tests/install -B ${WORK_DIR}/consumer -DCMAKE_BUILD_TYPE=Release
    -DCMAKE_PREFIX_PATH=${prefix} -DIK6R_EXAMPLE_DIR=${SOURCE_DIR}/examples)
run(${CMAKE_COMMAND} --build ${WORK_DIR}/consumer -j2)
run(${WORK_DIR}/consumer/forward_kinematics 0 1.2 1.5 0 0.4 0)
message(STATUS "forward_kinematics, built against the installed ik6r:\n${last_output}")
run(${WORK_DIR}/consumer/track_circle)
message(STATUS "track_circle built and ran against ${prefix}")
