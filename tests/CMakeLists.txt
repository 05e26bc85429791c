find_package(GTest REQUIRED)
include(GoogleTest)
# Each part owns its folder; a part that is not built is skipped.
add_subdirectory(solver)
foreach(part serial backend e2e)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
