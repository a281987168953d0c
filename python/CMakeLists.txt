# [scale] Python module `tagforge` (pybind11 + numpy from Debian), built into
# ${CMAKE_BINARY_DIR}/python so that PYTHONPATH=build/python finds it. Missing pybind11, Python
# headers or numpy skip the module with a message; the rest of the build goes on.

# The Debian interpreter has numpy; a pyenv shim first on PATH may not.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter for the tagforge module and its test")
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module)
if(NOT Python3_FOUND)
  message(STATUS "tagforge Python module: skipped (no Python 3 interpreter with development headers)")
  set(TAGFORGE_PYTHON_MODULE OFF PARENT_SCOPE)
  return()
endif()
execute_process(COMMAND ${Python3_EXECUTABLE} -c "import numpy" RESULT_VARIABLE tf_numpy_rc OUTPUT_QUIET ERROR_QUIET)
if(NOT tf_numpy_rc EQUAL 0)
  message(STATUS "tagforge Python module: skipped (numpy missing for ${Python3_EXECUTABLE}; apt-get install python3-numpy)")
  set(TAGFORGE_PYTHON_MODULE OFF PARENT_SCOPE)
  return()
endif()
find_package(pybind11 CONFIG QUIET)
if(NOT pybind11_FOUND)
  message(STATUS "tagforge Python module: skipped (pybind11 not found; apt-get install pybind11-dev)")
  set(TAGFORGE_PYTHON_MODULE OFF PARENT_SCOPE)
  return()
endif()
message(STATUS "tagforge Python module: ${Python3_EXECUTABLE} (Python ${Python3_VERSION}), pybind11 ${pybind11_VERSION}")

pybind11_add_module(tagforge_python MODULE NO_EXTRAS
  module.cpp
  convert.cpp
  bind_geometry.cpp
  bind_em.cpp
  bind_design.cpp
  bind_readout.cpp)
tagforge_glue_o1(tagforge_python)
set_target_properties(tagforge_python PROPERTIES
  OUTPUT_NAME tagforge
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)
target_link_libraries(tagforge_python PRIVATE tagforge::geometry tagforge::solid tagforge::em tagforge::design tagforge::report
  tagforge::readout tagforge::warnings)

set(TAGFORGE_PYTHON_MODULE ON PARENT_SCOPE)
set(TAGFORGE_PYTHON_EXECUTABLE ${Python3_EXECUTABLE} PARENT_SCOPE)
