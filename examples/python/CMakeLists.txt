# examples/python: the ik6r Python package in use, each run under ctest (label `examples`) with
# Debian's python3 and this build's package first on the path; outputs go to the build folder.
set(IK6R_PY_ENV "PYTHONPATH=${IK6R_PYTHON_DIR};PYTHONDONTWRITEBYTECODE=1;PYTHONNOUSERSITE=1")
set(IK6R_PY_EXAMPLES ${CMAKE_CURRENT_SOURCE_DIR})

add_test(NAME examples.python_trajectory
  COMMAND ${Python_EXECUTABLE} ${IK6R_PY_EXAMPLES}/trajectory.py --csv ${CMAKE_CURRENT_BINARY_DIR}/trajectory.csv)
add_test(NAME examples.python_trajectory_kuka
  COMMAND ${Python_EXECUTABLE} ${IK6R_PY_EXAMPLES}/trajectory.py --arm kuka-kr6-r700)
add_test(NAME examples.python_reachability_plot
  COMMAND ${Python_EXECUTABLE} ${IK6R_PY_EXAMPLES}/reachability_plot.py --step 0.05 --orientations 32
          --output ${CMAKE_CURRENT_BINARY_DIR}/reachability.png)
# 10^6 poses on a LocalCluster of two worker processes (python3-dask, python3-distributed).
add_test(NAME examples.python_dask_batch
  COMMAND ${Python_EXECUTABLE} ${IK6R_PY_EXAMPLES}/dask_batch.py --poses 1e6 --chunk 250000 --workers 2 --min-ok 0.999)
set_tests_properties(examples.python_trajectory examples.python_trajectory_kuka examples.python_reachability_plot
  examples.python_dask_batch PROPERTIES LABELS "examples;python" TIMEOUT 180 ENVIRONMENT "${IK6R_PY_ENV}"
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
