# `cmake --install`: the public headers, the static libraries of the method and scene
# interfaces with the built-in methods and scenes, the `bench` tool, a CMake package
# (find_package(WrenchBench) -> WrenchBench::core, ::framework, ::methods, ::scenes) and the
# pkg-config files wrenchbench.pc and wrenchbench-scenes.pc. The experiment, results, runner,
# report and recording libraries serve `bench` only and are not installed.
#
# Headers keep the include paths the sources use (`#include "framework/core/problem.hpp"`)
# under <prefix>/include/wrenchbench, the one include directory of every installed target.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(WB_INSTALL_INCLUDEDIR ${CMAKE_INSTALL_INCLUDEDIR}/wrenchbench)
set(WB_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/WrenchBench)

# Every library target defined in `dir` and its subdirectories.
function(wb_collect_library_targets dir out)
  get_property(targets DIRECTORY ${dir} PROPERTY BUILDSYSTEM_TARGETS)
  set(found "")
  foreach(t ${targets})
    get_target_property(type ${t} TYPE)
    if(type STREQUAL "STATIC_LIBRARY" OR type STREQUAL "SHARED_LIBRARY")
      list(APPEND found ${t})
    endif()
  endforeach()
  get_property(subdirs DIRECTORY ${dir} PROPERTY SUBDIRECTORIES)
  foreach(sub ${subdirs})
    wb_collect_library_targets(${sub} sub_found)
    list(APPEND found ${sub_found})
  endforeach()
  set(${out} ${found} PARENT_SCOPE)
endfunction()

wb_collect_library_targets(${PROJECT_SOURCE_DIR}/methods WB_INSTALL_METHOD_TARGETS)
wb_collect_library_targets(${PROJECT_SOURCE_DIR}/scenes WB_INSTALL_SCENE_TARGETS)
set(WB_INSTALL_TARGETS wb_core wb_framework wb_jsonl ${WB_INSTALL_METHOD_TARGETS}
    ${WB_INSTALL_SCENE_TARGETS})

# Exported as WrenchBench::<name without wb_>; the same names as aliases in this build, for
# projects that add WrenchBench with add_subdirectory.
foreach(t ${WB_INSTALL_TARGETS})
  string(REGEX REPLACE "^wb_" "" export_name ${t})
  set_target_properties(${t} PROPERTIES EXPORT_NAME ${export_name})
  add_library(WrenchBench::${export_name} ALIAS ${t})
endforeach()

# What the build tree gets from wb_options (the source root as include directory, compile
# definitions that change header code) the installed targets state themselves; the warning
# flags and -Werror stay in this build.
target_compile_features(wb_core PUBLIC cxx_std_20)
target_compile_definitions(wb_core INTERFACE $<INSTALL_INTERFACE:EIGEN_RUNTIME_NO_MALLOC>)
set(WB_PC_CFLAGS "-DEIGEN_RUNTIME_NO_MALLOC")
# Instrumented libraries need the sanitizer runtimes in whatever links them, and the same Eigen
# allocator as the libraries (see cmake/Warnings.cmake).
if(WB_SANITIZE)
  target_link_options(wb_core INTERFACE $<INSTALL_INTERFACE:-fsanitize=address,undefined>)
  target_compile_definitions(wb_core INTERFACE $<INSTALL_INTERFACE:EIGEN_MALLOC_ALREADY_ALIGNED=1>)
  string(APPEND WB_PC_CFLAGS " -DEIGEN_MALLOC_ALREADY_ALIGNED=1")
endif()

install(TARGETS ${WB_INSTALL_TARGETS} EXPORT WrenchBenchTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${WB_INSTALL_INCLUDEDIR})
install(TARGETS bench RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# Public headers: core, the plug-in interfaces, every method and scene header. scenes/bullet
# and scenes/ur5_plate/ur5_bullet.hpp are internal (they include Bullet's headers, which no
# public header does), and so is every methods/**/detail folder (a method's internals, e.g. the
# ipm's packed kernels, whose layout depends on WB_LANES_MULTIVERSION).
install(DIRECTORY framework/core DESTINATION ${WB_INSTALL_INCLUDEDIR}/framework
        FILES_MATCHING PATTERN "*.hpp")
install(FILES framework/catalog.hpp framework/method.hpp framework/params.hpp framework/scene.hpp
        DESTINATION ${WB_INSTALL_INCLUDEDIR}/framework)
install(DIRECTORY methods DESTINATION ${WB_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.hpp"
        PATTERN detail EXCLUDE)
install(DIRECTORY scenes DESTINATION ${WB_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.hpp"
        PATTERN bullet EXCLUDE PATTERN ur5_bullet.hpp EXCLUDE)

install(EXPORT WrenchBenchTargets NAMESPACE WrenchBench:: DESTINATION ${WB_INSTALL_CMAKEDIR})
configure_package_config_file(cmake/WrenchBenchConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/WrenchBenchConfig.cmake
                              INSTALL_DESTINATION ${WB_INSTALL_CMAKEDIR})
# 0.y: a minor release may change the C++ interface, so only the same major.minor matches.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/WrenchBenchConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/WrenchBenchConfig.cmake
              ${PROJECT_BINARY_DIR}/WrenchBenchConfigVersion.cmake
        DESTINATION ${WB_INSTALL_CMAKEDIR})

# pkg-config: static libraries, so Libs lists every archive in link order (dependents first)
# and Requires the packages they call into.
set(WB_PC_METHOD_LIBS "-lwb_methods")
foreach(t ${WB_INSTALL_METHOD_TARGETS})
  if(NOT t STREQUAL "wb_methods")
    string(APPEND WB_PC_METHOD_LIBS " -l${t}")
  endif()
endforeach()
set(WB_PC_SCENE_LIBS "-lwb_scenes")
foreach(t ${WB_INSTALL_SCENE_TARGETS})
  if(NOT t STREQUAL "wb_scenes" AND NOT t STREQUAL "wb_scene_common"
     AND NOT t STREQUAL "wb_scene_bullet")
    string(APPEND WB_PC_SCENE_LIBS " -l${t}")
  endif()
endforeach()
string(APPEND WB_PC_SCENE_LIBS " -lwb_scene_bullet -lwb_scene_common")
if(WB_SANITIZE)
  set(WB_PC_LIBS_EXTRA " -fsanitize=address,undefined")
else()
  set(WB_PC_LIBS_EXTRA "")
endif()
# Relocatable: the prefix is found from the .pc file's own directory, so `cmake --install
# --prefix DIR` and DESTDIR work without reconfiguring.
file(RELATIVE_PATH WB_PC_PREFIX_FROM_PCFILEDIR /prefix/${CMAKE_INSTALL_LIBDIR}/pkgconfig /prefix)
string(REGEX REPLACE "/$" "" WB_PC_PREFIX_FROM_PCFILEDIR "${WB_PC_PREFIX_FROM_PCFILEDIR}")
configure_file(cmake/wrenchbench.pc.in ${PROJECT_BINARY_DIR}/wrenchbench.pc @ONLY)
configure_file(cmake/wrenchbench-scenes.pc.in ${PROJECT_BINARY_DIR}/wrenchbench-scenes.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/wrenchbench.pc ${PROJECT_BINARY_DIR}/wrenchbench-scenes.pc
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
