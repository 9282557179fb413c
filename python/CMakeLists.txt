# The Python module `wrenchbench` (pybind11 + numpy), on top of the framework: the package
# directory build/<preset>/python/wrenchbench holds __init__.py and the compiled _core, so
# `PYTHONPATH=build/<preset>/python python3 -c 'import wrenchbench'` works without installing.

# The interpreter: -DPython3_EXECUTABLE=… when given, else the first of `python3` on PATH and
# /usr/bin/python3 that imports numpy (a python3 on PATH from pyenv or a virtualenv often lacks
# Debian's python3-numpy).
if(NOT Python3_EXECUTABLE)
  find_program(WB_PATH_PYTHON3 NAMES python3 NO_CACHE)
  foreach(candidate ${WB_PATH_PYTHON3} /usr/bin/python3)
    if(EXISTS "${candidate}")
      execute_process(COMMAND "${candidate}" -c "import numpy" RESULT_VARIABLE numpy_missing
                      OUTPUT_QUIET ERROR_QUIET)
      if(numpy_missing EQUAL 0)
        set(Python3_EXECUTABLE "${candidate}" CACHE FILEPATH "Python interpreter for the module")
        break()
      endif()
    endif()
  endforeach()
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG)
if(NOT Python3_FOUND OR NOT pybind11_FOUND OR NOT Python3_EXECUTABLE)
  message(WARNING "Python module wrenchbench not built: needs python3-dev, python3-numpy and "
                  "pybind11-dev (scripts/setup.sh installs them), or -DWB_BUILD_PYTHON=OFF")
  return()
endif()
message(STATUS "Python module wrenchbench for ${Python3_EXECUTABLE} (${Python3_VERSION})")

set(WB_PYTHON_PACKAGE_DIR ${CMAKE_CURRENT_BINARY_DIR}/wrenchbench)
# NO_EXTRAS: no link-time optimisation or stripping (the libraries are not built for LTO).
pybind11_add_module(wb_python MODULE NO_EXTRAS src/module.cpp)
target_link_libraries(wb_python PRIVATE wb_methods wb_scenes wb_results)
target_compile_definitions(wb_python PRIVATE WB_VERSION="${PROJECT_VERSION}")
set_target_properties(wb_python PROPERTIES OUTPUT_NAME _core
                      LIBRARY_OUTPUT_DIRECTORY ${WB_PYTHON_PACKAGE_DIR})
# The pure-Python part, copied next to _core whenever it changes.
add_custom_command(OUTPUT ${WB_PYTHON_PACKAGE_DIR}/__init__.py
                   COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/wrenchbench/__init__.py
                           ${WB_PYTHON_PACKAGE_DIR}/__init__.py
                   DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/wrenchbench/__init__.py)
add_custom_target(wb_python_package ALL DEPENDS ${WB_PYTHON_PACKAGE_DIR}/__init__.py)
add_dependencies(wb_python wb_python_package)
set(WB_PYTHON_EXECUTABLE ${Python3_EXECUTABLE} PARENT_SCOPE)
