# A consumer of the installed WrenchBench package: a 1 kHz loop that decomposes a two-arm
# wrench with `opt`, warm-started. Build it against an installed prefix:
#   cmake -S examples/controller -B build/controller -DCMAKE_PREFIX_PATH=<prefix>
#   cmake --build build/controller && build/controller/controller
cmake_minimum_required(VERSION 3.16)
project(wrenchbench_controller LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Only the methods: Eigen3 and Ipopt are looked up, Bullet (the scenes) is not needed.
find_package(WrenchBench 0.1 REQUIRED COMPONENTS methods)

add_executable(controller main.cpp allocation_count.cpp)
target_link_libraries(controller PRIVATE WrenchBench::methods)
target_compile_options(controller PRIVATE -Wall -Wextra -Wpedantic -Wconversion -Wshadow)
