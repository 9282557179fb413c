# Core: wrench types, grasp matrix, measures, errors. Depends on Eigen only.
add_library(wb_core STATIC
  core/decomposition.cpp
  core/error.cpp
  core/grasp.cpp
  core/measures.cpp)
# wb_options (warnings, the source root as include directory) applies inside this build only;
# the installed targets carry their own include directory (cmake/Install.cmake).
target_link_libraries(wb_core PUBLIC Eigen3::Eigen $<BUILD_INTERFACE:wb_options>)

# Plug-in interfaces: methods, parameters, catalogues.
add_library(wb_framework STATIC
  catalog.cpp
  method.cpp
  params.cpp)
target_link_libraries(wb_framework PUBLIC wb_core)

# The JSON Lines contract of `bench decompose`, also spoken to external methods.
add_subdirectory(jsonl)

# Experiments, results database, runner and reports (issue 6): core ← methods, scenes ← runner ← app.
add_subdirectory(experiment)
add_subdirectory(results)
add_subdirectory(runner)
add_subdirectory(report)

# Recorded sensor data for bench analyze.
add_subdirectory(recording)
