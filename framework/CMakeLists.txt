# Core: wrench types, grasp matrix, measures, errors. Depends on Eigen only.
add_library(wb_core STATIC
  core/decomposition.cpp
  core/error.cpp
  core/grasp.cpp
  core/measures.cpp)
target_link_libraries(wb_core PUBLIC Eigen3::Eigen wb_options)

# Plug-in interfaces: methods, parameters, catalogues.
add_library(wb_framework STATIC
  catalog.cpp
  method.cpp
  params.cpp)
target_link_libraries(wb_framework PUBLIC wb_core)
