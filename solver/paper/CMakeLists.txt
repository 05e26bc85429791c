# ik6r::paper: the paper's evaluation protocol (sections 6.1 and 6.6: seeded joints, Tables 3
# and 4, their printed form) and its accuracy floor, on top of ik6r::solver, for the CLI's
# paper-table, the firmware and its host twin, the benchmarks and the tests. It is how the
# paper measures the algorithm, not the algorithm, so it is neither in ik6r::solver nor
# installed with it (cmake/Ik6rInstall.cmake). Header only, no heap: the firmware's cross build
# includes the same headers (firmware/target/CMakeLists.txt).
add_library(ik6r_paper INTERFACE)
add_library(ik6r::paper ALIAS ik6r_paper)
target_include_directories(ik6r_paper INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ik6r_paper INTERFACE ik6r::solver)
