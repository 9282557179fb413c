cmake_minimum_required(VERSION 3.25)
project(WrenchBench VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(WB_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(WB_WERROR "Treat warnings as errors" OFF)
option(WB_BUILD_TESTS "Build the test suite and benchmarks" ON)
option(WB_LANES_MULTIVERSION
       "Build the ipm's packed kernels for x86-64-v3 too, selected at load time by CPU features" ON)
if(NOT WB_LANES_MULTIVERSION)
  add_compile_definitions(WB_LANES_BASELINE_ONLY)
endif()

include(cmake/Dependencies.cmake)
include(cmake/Warnings.cmake)

# Code version recorded in every experiment (the reproducibility record of the `experiments` table).
find_package(Git QUIET)
set(WB_GIT_COMMIT "unknown")
if(GIT_FOUND AND EXISTS "${CMAKE_SOURCE_DIR}/.git")
  execute_process(COMMAND ${GIT_EXECUTABLE} rev-parse HEAD WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
                  OUTPUT_VARIABLE WB_GIT_COMMIT OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
endif()

add_subdirectory(framework)
add_subdirectory(methods)
add_subdirectory(scenes)
add_subdirectory(framework/app)
include(cmake/Install.cmake)

if(WB_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
