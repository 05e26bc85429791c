# The ik6r Python package's pytest suite, one ctest test per file (label `python`), run with the
# interpreter the module was built for and the build's package first on the path, so it tests
# this build whatever the .pth from scripts/setup points at. No bytecode or pytest cache is
# written into the source tree.
set(IK6R_PYTHON_TESTS test_api test_batch test_errors test_gil test_stub test_readme)
foreach(t IN LISTS IK6R_PYTHON_TESTS)
  add_test(NAME python.${t}
    COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/${t}.py
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(python.${t} PROPERTIES LABELS python TIMEOUT 300
    ENVIRONMENT "PYTHONPATH=${IK6R_PYTHON_DIR};PYTHONDONTWRITEBYTECODE=1;PYTHONNOUSERSITE=1")
endforeach()
# bench/python's script at a small N, so that it cannot rot (its figures mean nothing here).
add_test(NAME python.bench_smoke
  COMMAND ${Python_EXECUTABLE} ${PROJECT_SOURCE_DIR}/bench/python/bench_batch.py --n 2000 --repeat 1 --calls 1000)
set_tests_properties(python.bench_smoke PROPERTIES LABELS python TIMEOUT 120
  ENVIRONMENT "PYTHONPATH=${IK6R_PYTHON_DIR};PYTHONDONTWRITEBYTECODE=1;PYTHONNOUSERSITE=1")
