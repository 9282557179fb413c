# cmake -DSOURCE_DIR=… -DBUILD_DIR=… -DGENERATOR=… -DCXX_COMPILER=… [-DCXX_LAUNCHER=…]
#       -DBUILD_TYPE=… -DCXX_FLAGS=… -DCXX_FLAGS_CONFIG=… -DPKG_CONFIG=… -P install_example.cmake
# Installs BUILD_DIR into a temporary prefix outside the source and build trees and uses it as
# an outside project would (see tests/install/CMakeLists.txt).
cmake_minimum_required(VERSION 3.25)

function(run what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${what} failed (${rc}):\n${out}\n${err}")
  endif()
  set(run_output "${out}" PARENT_SCOPE)
endfunction()

# A fixed directory per build tree (compiler caches hit on reruns; two build trees never
# share one), outside the source and build trees so that the path checks below mean something.
string(MD5 build_hash "${BUILD_DIR}")
string(SUBSTRING "${build_hash}" 0 12 build_hash)
set(work "/tmp/wrenchbench-install-test-${build_hash}")
set(prefix "${work}/prefix")
file(REMOVE_RECURSE "${work}")
file(MAKE_DIRECTORY "${work}")

run("cmake --install" ${CMAKE_COMMAND} --install "${BUILD_DIR}" --prefix "${prefix}")

# 1. The package files name no path of the source or build tree (everything relative to the
#    prefix they are installed in).
file(GLOB package_files "${prefix}/lib*/cmake/WrenchBench/*.cmake" "${prefix}/lib*/pkgconfig/*.pc")
list(LENGTH package_files package_file_count)
if(package_file_count LESS 6)
  message(FATAL_ERROR "expected the CMake package (4 files) and 2 pkg-config files, got: ${package_files}")
endif()
foreach(f ${package_files})
  file(READ "${f}" text)
  foreach(tree "${SOURCE_DIR}" "${BUILD_DIR}")
    string(FIND "${text}" "${tree}" at)
    if(NOT at EQUAL -1)
      message(FATAL_ERROR "${f} names the build-time path ${tree}")
    endif()
  endforeach()
endforeach()

# 2. Every project include in an installed header was installed too.
file(GLOB_RECURSE headers RELATIVE "${prefix}/include/wrenchbench" "${prefix}/include/wrenchbench/*.hpp")
foreach(h ${headers})
  file(STRINGS "${prefix}/include/wrenchbench/${h}" includes REGEX "^#include \"")
  foreach(line ${includes})
    string(REGEX REPLACE "^#include \"([^\"]+)\".*" "\\1" included "${line}")
    if(NOT EXISTS "${prefix}/include/wrenchbench/${included}")
      message(FATAL_ERROR "installed ${h} includes \"${included}\", which is not installed")
    endif()
  endforeach()
endforeach()

# 3. find_package(WrenchBench) from the prefix: configure, build and run examples/controller
#    (COMPONENTS methods) and tests/install/scenes_consumer (every component, Bullet linked).
function(configure_consumer source build)
  set(args -S "${source}" -B "${build}" -G "${GENERATOR}" "-DCMAKE_PREFIX_PATH=${prefix}"
      "-DCMAKE_CXX_COMPILER=${CXX_COMPILER}" "-DCMAKE_BUILD_TYPE=${BUILD_TYPE}"
      "-DCMAKE_CXX_FLAGS=${CXX_FLAGS}" -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF)
  if(BUILD_TYPE)
    string(TOUPPER "${BUILD_TYPE}" config)
    list(APPEND args "-DCMAKE_CXX_FLAGS_${config}=${CXX_FLAGS_CONFIG}")
  endif()
  if(CXX_LAUNCHER)
    list(APPEND args "-DCMAKE_CXX_COMPILER_LAUNCHER=${CXX_LAUNCHER}")
  endif()
  run("configuring ${source}" ${CMAKE_COMMAND} ${args})
  file(STRINGS "${build}/CMakeCache.txt" found_dir REGEX "^WrenchBench_DIR:")
  if(NOT found_dir MATCHES "=${prefix}/")
    message(FATAL_ERROR "${source} found WrenchBench elsewhere: ${found_dir}")
  endif()
endfunction()

set(scenes_source "${work}/scenes-consumer")
file(MAKE_DIRECTORY "${scenes_source}")
file(COPY_FILE "${CMAKE_CURRENT_LIST_DIR}/scenes_consumer/CMakeLists.txt.in"
     "${scenes_source}/CMakeLists.txt")
file(COPY_FILE "${CMAKE_CURRENT_LIST_DIR}/scenes_consumer/main.cpp" "${scenes_source}/main.cpp")
set(scenes_build "${work}/scenes-consumer-build")
configure_consumer("${scenes_source}" "${scenes_build}")
run("building tests/install/scenes_consumer" ${CMAKE_COMMAND} --build "${scenes_build}")
run("tests/install/scenes_consumer" "${scenes_build}/scenes_consumer")
message("${run_output}")
if(NOT run_output MATCHES "walker: ([1-9][0-9]*) samples, ([0-9]+) ok")
  message(FATAL_ERROR "scenes_consumer printed:\n${run_output}")
endif()
if(NOT CMAKE_MATCH_1 EQUAL CMAKE_MATCH_2)
  message(FATAL_ERROR "pinv failed on walker samples from the installed scenes")
endif()

set(example_build "${work}/controller-build")
configure_consumer("${SOURCE_DIR}/examples/controller" "${example_build}")
run("building examples/controller" ${CMAKE_COMMAND} --build "${example_build}")

# 1000 samples at 1 kHz: one second.
run("examples/controller" "${example_build}/controller" --samples 1000)
set(printed "${run_output}")
message("${printed}")

# What the controller must print for this grasp (its header derives the answer: F_I = squeeze,
# T_I = 0). F_I: at this optimum the force balls are active with zero multipliers (not strictly
# complementary), so the ipm's distance to the optimum is O(√gap): √1e-8 (its acceptable gap
# when progress stalls) = 1e-4 of the squeeze; measured 7.6e-6 to 1.2e-5. T_I: the twists' balls are
# active with nonzero multipliers, so the error is O(gap): 1e-6 leaves 100× over 1e-8 (measured
# 3e-14 to 3e-13); the pseudoinverse's equal split gives 0.40.
if(NOT printed MATCHES "samples: 1000 ok, 0 failed")
  message(FATAL_ERROR "expected 1000 ok samples")
endif()
# The counter must see the preparation's allocations (creating the method, sizing buffers),
# else its zero for the loop would mean nothing.
if(NOT printed MATCHES "heap allocations: [1-9][0-9]* while preparing, 0 in the loop\n")
  message(FATAL_ERROR "expected allocations while preparing and none in the loop")
endif()
string(REGEX MATCH "N = ([0-9.e+-]+) of the squeeze" m "${printed}")
set(f_i_relative "${CMAKE_MATCH_1}")
string(REGEX MATCH "N m = ([0-9.e+-]+) of the twist" m "${printed}")
set(t_i_relative "${CMAKE_MATCH_1}")
if(f_i_relative STREQUAL "" OR t_i_relative STREQUAL "")
  message(FATAL_ERROR "no F_I or T_I error in the output")
endif()
# if() compares numbers as doubles, exponents included.
if(NOT f_i_relative LESS 1e-4)
  message(FATAL_ERROR "F_I differs from the squeeze by ${f_i_relative} of it (limit 1e-4)")
endif()
if(NOT t_i_relative LESS 1e-6)
  message(FATAL_ERROR "T_I is ${t_i_relative} of the twist (limit 1e-6)")
endif()

# 4. pkg-config: the Cflags resolve every include of the example, and the Libs link its objects.
set(ENV{PKG_CONFIG_PATH} "${prefix}/lib/pkgconfig")
run("pkg-config --cflags" ${PKG_CONFIG} --cflags wrenchbench)
separate_arguments(pc_cflags UNIX_COMMAND "${run_output}")
run("pkg-config --libs" ${PKG_CONFIG} --libs wrenchbench)
separate_arguments(pc_libs UNIX_COMMAND "${run_output}")
separate_arguments(flags UNIX_COMMAND "${CXX_FLAGS}")
run("preprocessing examples/controller/main.cpp with pkg-config's Cflags" ${CXX_COMPILER}
    -std=c++20 -E ${pc_cflags} "${SOURCE_DIR}/examples/controller/main.cpp" -o "${work}/main.ii")
file(GLOB objects "${example_build}/CMakeFiles/controller.dir/*.o")
run("linking the controller with pkg-config's Libs" ${CXX_COMPILER} ${flags} ${objects}
    ${pc_libs} -o "${work}/controller-pkg-config")
run("the pkg-config-linked controller" "${work}/controller-pkg-config" --samples 200 --unpaced)
if(NOT run_output MATCHES "samples: 200 ok, 0 failed")
  message(FATAL_ERROR "the pkg-config-linked controller printed:\n${run_output}")
endif()

file(REMOVE_RECURSE "${work}")
message("installed package, find_package and pkg-config consumers: ok")
