# The solver's portable sources: the host library and the Cortex-M7 firmware build both list
# them from here, so a new source cannot be missing from one of them.
set(IK6R_SOLVER_PORTABLE_SOURCES
    ${CMAKE_CURRENT_LIST_DIR}/src/forward.cpp
    ${CMAKE_CURRENT_LIST_DIR}/src/inverse.cpp
    ${CMAKE_CURRENT_LIST_DIR}/src/inverse_lanes.cpp
    ${CMAKE_CURRENT_LIST_DIR}/src/atan2_batch.cpp
    ${CMAKE_CURRENT_LIST_DIR}/src/sp_fpu.cpp)
