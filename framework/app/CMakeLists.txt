# The `bench` command-line tool: CLI11 subcommands, one file each; main stays tiny.
file(GLOB WB_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM WB_APP_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
add_library(wb_app STATIC ${WB_APP_SOURCES})
target_link_libraries(wb_app PUBLIC wb_methods wb_scenes wb_runner wb_report wb_recording wb_jsonl CLI11::CLI11
                      PRIVATE nlohmann_json::nlohmann_json)
target_compile_definitions(wb_app PRIVATE WB_VERSION="${PROJECT_VERSION}"
                           WB_GIT_COMMIT="${WB_GIT_COMMIT}")
add_executable(bench main.cpp)
target_link_libraries(bench PRIVATE wb_app)
# `build/<preset>/bench`, as the README says.
set_target_properties(bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
