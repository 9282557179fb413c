# pytest of the Python module (python/), run by the interpreter it was built for. The module
# is imported from the build tree (PYTHONPATH), never installed.
if(NOT TARGET wb_python)
  return()
endif()
execute_process(COMMAND ${WB_PYTHON_EXECUTABLE} -c "import pytest, pandas"
                RESULT_VARIABLE wb_pytest_missing OUTPUT_QUIET ERROR_QUIET)
if(NOT wb_pytest_missing EQUAL 0)
  message(WARNING "python_module test not registered: needs python3-pytest and python3-pandas "
                  "(scripts/setup.sh installs them)")
  return()
endif()
set(wb_python_env
    "PYTHONPATH=${CMAKE_BINARY_DIR}/python"
    "WB_BENCH=$<TARGET_FILE:bench>"
    "WB_SOURCE_DIR=${CMAKE_SOURCE_DIR}"
    "PYTHONDONTWRITEBYTECODE=1")
add_test(NAME python_module
         COMMAND ${WB_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider
                 ${CMAKE_CURRENT_SOURCE_DIR}/test_wrenchbench.py
         WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
if(WB_SANITIZE)
  # The interpreter is not built with ASan, so the runtime must be loaded before anything else
  # (LD_PRELOAD) for the instrumented module to load, and libstdc++ with it: ASan resolves its
  # __cxa_throw interceptor at start-up, before the module would bring libstdc++ in (else the
  # first C++ exception aborts with "real___cxa_throw != 0"). Leak checking is off for this test
  # only: CPython deliberately keeps its objects at exit, which LeakSanitizer would report.
  execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libasan.so
                  OUTPUT_VARIABLE wb_libasan OUTPUT_STRIP_TRAILING_WHITESPACE)
  execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libstdc++.so
                  OUTPUT_VARIABLE wb_libstdcxx OUTPUT_STRIP_TRAILING_WHITESPACE)
  list(APPEND wb_python_env "LD_PRELOAD=${wb_libasan}:${wb_libstdcxx}"
       "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1:strict_string_checks=1")
endif()
set_tests_properties(python_module PROPERTIES ENVIRONMENT "${wb_python_env}"
                     TIMEOUT ${WB_TEST_TIMEOUT_S} LABELS python)
