# python/: the `ik6r` Python package (pybind11 over the solver). The build lays out a complete
# package in <build>/python/ik6r: the extension module _ik6r and the pure-Python files copied
# from python/ik6r. scripts/setup points Debian's python3 at <build>/python with a .pth file
# (python/README.md), and the tests put it on PYTHONPATH themselves.

# Debian's interpreter by default: its python3-numpy, python3-pytest and python3-dask are the
# ones the package is built and tested against (a python3 earlier in PATH, e.g. pyenv's, has none).
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python the ik6r module is built for")
endif()
find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.10 CONFIG REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(Threads REQUIRED)

# A shared object needs position-independent code, and the solver's libraries are built without
# it (PIC would cost the server and the benchmarks nothing they need). So the module links
# copies of ik6r_solver, ik6r_arm_description and ik6r_solver_threads built with -fPIC from the same sources, with
# the same options, definitions and per-source flags, read off the original targets: a change
# to solver/CMakeLists.txt reaches the copies without an edit here. Hidden visibility keeps the
# solver's symbols inside the module (and lets the compiler treat them as not interposable).
function(ik6r_python_pic_copy original copy)
  get_target_property(dir ${original} SOURCE_DIR)
  get_target_property(sources ${original} SOURCES)
  set(absolute)
  foreach(s IN LISTS sources)
    if(NOT IS_ABSOLUTE "${s}")
      set(s "${dir}/${s}")
    endif()
    list(APPEND absolute "${s}")
    foreach(p COMPILE_OPTIONS COMPILE_DEFINITIONS INCLUDE_DIRECTORIES)
      get_source_file_property(v "${s}" DIRECTORY "${dir}" ${p})
      if(v)
        set_source_files_properties("${s}" PROPERTIES ${p} "${v}")
      endif()
    endforeach()
  endforeach()
  add_library(${copy} STATIC ${absolute})
  foreach(p COMPILE_OPTIONS COMPILE_DEFINITIONS COMPILE_FEATURES INCLUDE_DIRECTORIES LINK_LIBRARIES
            INTERFACE_COMPILE_OPTIONS INTERFACE_COMPILE_DEFINITIONS INTERFACE_COMPILE_FEATURES
            INTERFACE_INCLUDE_DIRECTORIES INTERFACE_SYSTEM_INCLUDE_DIRECTORIES INTERFACE_LINK_LIBRARIES)
    get_target_property(v ${original} ${p})
    if(v)
      # Links to the other copied library go to its copy.
      string(REGEX REPLACE "(^|;|:)(ik6r::solver|ik6r_solver)(;|>|$)" "\\1ik6r_python_solver\\3" v "${v}")
      set_property(TARGET ${copy} PROPERTY ${p} "${v}")
    endif()
  endforeach()
  set_target_properties(${copy} PROPERTIES POSITION_INDEPENDENT_CODE ON
    CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
endfunction()
ik6r_python_pic_copy(ik6r_solver ik6r_python_solver)
ik6r_python_pic_copy(ik6r_arm_description ik6r_python_arm_description)
ik6r_python_pic_copy(ik6r_solver_threads ik6r_python_solver_threads)

set(IK6R_PYTHON_DIR ${CMAKE_BINARY_DIR}/python CACHE INTERNAL "Where the build lays out the ik6r package")
# NO_EXTRAS: no LTO (the module only calls into the solver copies, which are not LTO objects).
pybind11_add_module(ik6r_python MODULE NO_EXTRAS src/module.cpp)
set_target_properties(ik6r_python PROPERTIES OUTPUT_NAME _ik6r
  LIBRARY_OUTPUT_DIRECTORY ${IK6R_PYTHON_DIR}/ik6r)
target_link_libraries(ik6r_python PRIVATE ik6r_python_solver ik6r_python_arm_description ik6r_python_solver_threads)
target_compile_options(ik6r_python PRIVATE -fno-math-errno)
target_compile_definitions(ik6r_python PRIVATE IK6R_VERSION="${PROJECT_VERSION}")
ik6r_strict_warnings(ik6r_python)

# The pure-Python part and the typing stubs, copied next to the module on every change.
set(IK6R_PYTHON_FILES __init__.py _ik6r.pyi py.typed)
set(copied)
foreach(f IN LISTS IK6R_PYTHON_FILES)
  add_custom_command(OUTPUT ${IK6R_PYTHON_DIR}/ik6r/${f}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/ik6r/${f} ${IK6R_PYTHON_DIR}/ik6r/${f}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/ik6r/${f} VERBATIM)
  list(APPEND copied ${IK6R_PYTHON_DIR}/ik6r/${f})
endforeach()
add_custom_target(ik6r_python_files ALL DEPENDS ${copied})
add_dependencies(ik6r_python ik6r_python_files)
